#include "index/projection.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTurn = 2 * std::numbers::pi;

}  // namespace

Vec3 UnitDirection(Angles angles) {
  const double s = std::sin(angles.zenith);
  return {std::cos(angles.azimuth) * s, std::sin(angles.azimuth) * s, std::cos(angles.zenith)};
}

Angles AnglesOf(const Vec3& d) {
  const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(r > 0)) return {};
  return {std::atan2(d[1], d[0]), std::acos(std::clamp(d[2] / r, -1.0, 1.0))};
}

double WrapAzimuth(double angle) {
  double a = std::remainder(angle, kTurn);  // in [−π, π]
  if (a <= -kPi) a += kTurn;
  return a;
}

double AngleBetween(const Vec3& a, const Vec3& b) {
  // atan2(|a × b|, a · b) stays accurate for tiny angles, where acos of the dot product does not.
  const Vec3 c{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  return std::atan2(std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]),
                    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
}

Result<ScanLattice> ScanLattice::Create(std::uint32_t columns, std::uint32_t rows,
                                        double azimuth_start, double azimuth_step,
                                        double zenith_start, double zenith_step, bool wraps) {
  if (columns == 0 || rows == 0)
    return Status::InvalidArgument("a scan lattice needs at least one column and one row");
  if (!std::isfinite(azimuth_start) || !std::isfinite(zenith_start) ||
      !std::isfinite(azimuth_step) || !std::isfinite(zenith_step) || azimuth_step == 0 ||
      zenith_step == 0)
    return Status::Unsupported(
        "the scan has no angular lattice (azimuth step " + std::to_string(azimuth_step) +
        ", zenith step " + std::to_string(zenith_step) + " rad): its angles were not estimated");
  ScanLattice lattice;
  lattice.columns_ = columns;
  lattice.rows_ = rows;
  lattice.wraps_ = wraps;
  lattice.azimuth_start_ = azimuth_start;
  lattice.azimuth_step_ = azimuth_step;
  lattice.zenith_start_ = zenith_start;
  lattice.zenith_step_ = zenith_step;
  lattice.turn_columns_ = kTurn / std::abs(azimuth_step);
  return lattice;
}

Result<ScanLattice> ScanLattice::Pinhole(std::uint32_t columns, std::uint32_t rows,
                                         const PinholeCamera& camera) {
  if (!(camera.fx > 0) || !(camera.fy > 0) || !std::isfinite(camera.fx) ||
      !std::isfinite(camera.fy) || !std::isfinite(camera.cx) || !std::isfinite(camera.cy))
    return Status::InvalidArgument("a pinhole camera needs finite fx, fy > 0 and principal point");
  ScanLattice centre;
  centre.camera_ = camera;
  const Angles start = centre.AnglesAt({0, 0});
  ASBUILT_ASSIGN_OR_RETURN(ScanLattice lattice, Create(columns, rows, start.azimuth, -1 / camera.fx,
                                                       start.zenith, 1 / camera.fy, false));
  lattice.camera_ = camera;
  return lattice;
}

Result<ScanLattice> ScanLattice::FromScan(const ScanInfo& scan) {
  if (scan.camera) {
    auto lattice = Pinhole(scan.columns, scan.rows, *scan.camera);
    if (!lattice.ok()) return lattice.status().WithContext("scan " + std::to_string(scan.id));
    return lattice;
  }
  auto lattice = Create(scan.columns, scan.rows, scan.azimuth_start, scan.azimuth_step,
                        scan.zenith_start, scan.zenith_step, scan.azimuth_wraps);
  if (!lattice.ok()) return lattice.status().WithContext("scan " + std::to_string(scan.id));
  return lattice;
}

Angles ScanLattice::AnglesAt(CellPos cell) const {
  if (camera_) {  // the camera's ray (u, v, 1) in the scanner frame: (1, −u, −v)
    const double v = (cell.row - camera_->cy) / camera_->fy;
    const double u = (cell.column - camera_->cx - camera_->skew * v) / camera_->fx;
    return AnglesOf({1.0, -u, -v});
  }
  return {WrapAzimuth(azimuth_start_ + cell.column * azimuth_step_),
          zenith_start_ + cell.row * zenith_step_};
}

CellPos ScanLattice::CellAt(Angles angles) const {
  if (camera_) {
    const Vec3 d = UnitDirection(angles);
    if (!(d[0] > 0)) return {std::nan(""), std::nan("")};  // behind the camera
    const double u = -d[1] / d[0], v = -d[2] / d[0];
    return {camera_->fx * u + camera_->skew * v + camera_->cx, camera_->fy * v + camera_->cy};
  }
  // Any column c + k·P (P = columns per turn) has the same azimuth; pick the one inside the grid.
  double column = WrapAzimuth(angles.azimuth - azimuth_start_) / azimuth_step_;
  const double period = turn_columns_;
  if (wraps_) {
    column -= period * std::floor((column + 0.5) / period);  // [−½, P − ½)
    // A turn a little longer than the columns leaves a sliver past the last cell's edge: it
    // goes to the centre of whichever edge cell is nearer (column 0's edge lies one period on).
    const double last_edge = static_cast<double>(columns_) - 0.5;
    if (column >= last_edge)
      column = column - last_edge > period - 0.5 - column ? 0.0 : static_cast<double>(columns_ - 1);
  } else {
    const double middle = (static_cast<double>(columns_) - 1) / 2;
    column -= period * std::round((column - middle) / period);
  }
  return {column, (angles.zenith - zenith_start_) / zenith_step_};
}

bool ScanLattice::Contains(CellPos cell) const {
  const auto inside = [](double v, std::uint32_t n) {
    return v >= -0.5 && v < static_cast<double>(n) - 0.5;
  };
  return inside(cell.row, rows_) && (wraps_ || inside(cell.column, columns_));
}

std::optional<CellCoord> ScanLattice::Cell(std::int64_t column, std::int64_t row) const {
  if (row < 0 || row >= std::int64_t{rows_}) return std::nullopt;
  const std::int64_t n = columns_;
  if (wraps_) {
    column %= n;
    if (column < 0) column += n;
  } else if (column < 0 || column >= n) {
    return std::nullopt;
  }
  return CellCoord{static_cast<std::uint32_t>(column), static_cast<std::uint32_t>(row)};
}

std::optional<CellCoord> ScanLattice::NearestCell(CellPos cell) const {
  if (!std::isfinite(cell.column) || !std::isfinite(cell.row)) return std::nullopt;
  // floor(v + ½) rounds every half-open cell [i − ½, i + ½) to i, edges included.
  return Cell(static_cast<std::int64_t>(std::floor(cell.column + 0.5)),
              static_cast<std::int64_t>(std::floor(cell.row + 0.5)));
}

Result<EquirectProjection> EquirectProjection::Create(const ScanLattice& lattice,
                                                      std::uint32_t width, std::uint32_t height) {
  if (width == 0 || height == 0)
    return Status::InvalidArgument("an image needs a non-zero width and height");
  EquirectProjection projection;
  projection.lattice_ = lattice;
  projection.width_ = width;
  projection.height_ = height;
  return projection;
}

namespace {

// The image axes against the grid's (index/projection.hpp: zenith up, azimuth to the left).
bool MirroredColumns(const ScanLattice& lattice) {
  return lattice.azimuth_step() > 0;
}
bool FlippedRows(const ScanLattice& lattice) {
  return lattice.zenith_step() < 0;
}

double ColumnOfX(const ScanLattice& lattice, std::uint32_t width, double x) {
  const double along = MirroredColumns(lattice) ? width - x : x;
  return along * lattice.columns() / width - 0.5;
}

double XOfColumn(const ScanLattice& lattice, std::uint32_t width, double column) {
  const double along = (column + 0.5) * width / lattice.columns();
  return MirroredColumns(lattice) ? width - along : along;
}

}  // namespace

double EquirectProjection::ColumnAt(double x) const {
  return ColumnOfX(lattice_, width_, x);
}

double EquirectProjection::RowAt(double y) const {
  const double along = FlippedRows(lattice_) ? height_ - y : y;
  return along * lattice_.rows() / height_ - 0.5;
}

CellPos EquirectProjection::CellAt(PixelPos pixel) const {
  return {ColumnAt(pixel.x), RowAt(pixel.y)};
}

PixelPos EquirectProjection::PixelAt(CellPos cell) const {
  const double y = (cell.row + 0.5) * height_ / lattice_.rows();
  return {XOfColumn(lattice_, width_, cell.column), FlippedRows(lattice_) ? height_ - y : y};
}

Result<MercatorProjection> MercatorProjection::Create(const ScanLattice& lattice,
                                                      std::uint32_t width, std::uint32_t height,
                                                      double max_latitude) {
  if (width == 0 || height == 0)
    return Status::InvalidArgument("an image needs a non-zero width and height");
  if (!(max_latitude > 0) || max_latitude > 89.9 * kPi / 180)
    return Status::InvalidArgument("the Mercator latitude limit must be in (0°, 89.9°]");
  if (lattice.camera())
    return Status::Unsupported(
        "a camera's cloud has no Mercator image (its rows are not of one zenith): use the "
        "equirect projection, which is the camera's picture");
  MercatorProjection projection;
  projection.lattice_ = lattice;
  projection.width_ = width;
  projection.height_ = height;
  projection.max_latitude_ = max_latitude;
  // The top is the edge of the smallest zenith (the largest ordinate), whichever row that is.
  const double first = projection.Ordinate(lattice.AnglesAt({0, -0.5}).zenith);
  const double last =
      projection.Ordinate(lattice.AnglesAt({0, static_cast<double>(lattice.rows()) - 0.5}).zenith);
  projection.top_ = std::max(first, last);
  projection.bottom_ = std::min(first, last);
  if (projection.top_ == projection.bottom_)
    return Status::Unsupported("the scan's zenith range lies beyond the Mercator latitude limit");
  return projection;
}

double MercatorProjection::Ordinate(double zenith) const {
  const double latitude = std::clamp(kPi / 2 - zenith, -max_latitude_, max_latitude_);
  return std::log(std::tan(kPi / 4 + latitude / 2));
}

double MercatorProjection::ZenithOfOrdinate(double ordinate) {
  return kPi / 2 - (2 * std::atan(std::exp(ordinate)) - kPi / 2);
}

double MercatorProjection::ColumnAt(double x) const {
  return ColumnOfX(lattice_, width_, x);
}

double MercatorProjection::RowAt(double y) const {
  const double m = top_ + (y / height_) * (bottom_ - top_);
  return (ZenithOfOrdinate(m) - lattice_.zenith_start()) / lattice_.zenith_step();
}

Angles MercatorProjection::AnglesAt(PixelPos pixel) const {
  return lattice_.AnglesAt({ColumnAt(pixel.x), RowAt(pixel.y)});
}

PixelPos MercatorProjection::PixelAt(Angles angles) const {
  const CellPos cell = lattice_.CellAt(angles);
  return {XOfColumn(lattice_, width_, cell.column),
          (Ordinate(angles.zenith) - top_) / (bottom_ - top_) * height_};
}

namespace web_map {

std::uint64_t LevelSize(int zoom) {
  return std::uint64_t{kTileSize} << zoom;
}

Angles AnglesAt(int zoom, PixelPos pixel) {
  const double n = static_cast<double>(LevelSize(zoom));
  const double latitude = std::atan(std::sinh(kPi * (1 - 2 * pixel.y / n)));
  return {WrapAzimuth(kPi - kTurn * pixel.x / n), kPi / 2 - latitude};
}

PixelPos PixelAt(int zoom, Angles angles) {
  const double n = static_cast<double>(LevelSize(zoom));
  double x = (kPi - WrapAzimuth(angles.azimuth)) / kTurn * n;
  if (x >= n) x -= n;
  const double latitude = kPi / 2 - angles.zenith;
  const double m = std::log(std::tan(kPi / 4 + latitude / 2));  // in [−π, π] inside the map
  return {x, (1 - m / kPi) / 2 * n};
}

int NativeZoom(const ScanLattice& lattice) {
  for (int zoom = 0; zoom < kMaxZoom; ++zoom)
    if (static_cast<double>(LevelSize(zoom)) >= lattice.turn_columns()) return zoom;
  return kMaxZoom;
}

}  // namespace web_map

}  // namespace asbuilt
