#include "engine/ingest/lattice_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>

#include "engine/ingest/scan_stats.hpp"

namespace asbuilt {
namespace {

double WrapAngle(double a) {
  while (a > std::numbers::pi)
    a -= 2 * std::numbers::pi;
  while (a <= -std::numbers::pi)
    a += 2 * std::numbers::pi;
  return a;
}

// std::llround without the library call: below 2^63, v − trunc(v) is exact and halves go away
// from zero; beyond (coordinates no scanner measures) the library decides.
std::int64_t RoundHalfAway(double v) {
  if (!(std::abs(v) < 9e18)) return std::llround(v);
  const auto t = static_cast<std::int64_t>(v);
  const double f = v - static_cast<double>(t);
  return t + (f >= 0.5) - (f <= -0.5);
}

// Rows sampled for the nominal angles: every 8th row of every column (cheap, and plenty for a
// least-squares line through thousands of samples).
constexpr std::uint32_t kRowSampling = 8;

}  // namespace

void QuantizePoints(const PtxPoints& points, double quantum, const std::array<double, 16>& m,
                    QuantizedPoints& out) {
  const std::size_t n = points.size();
  out.q.resize(3 * n);
  out.intensity.resize(n);
  out.rgb = points.rgb;
  out.returned = points.returned;
  out.with_colour = points.with_colour;
  out.clamped_intensity = points.clamped_intensity;
  out.stats = ScanStats{};
  ScanStats& s = out.stats;
  for (std::size_t i = 0; i < n; ++i) {
    if (!points.returned[i]) {
      out.q[3 * i] = out.q[3 * i + 1] = out.q[3 * i + 2] = 0;
      out.intensity[i] = 0;
      ++s.no_return;
      continue;
    }
    std::int64_t q[3];
    for (int k = 0; k < 3; ++k)
      q[k] = RoundHalfAway(points.xyz[3 * i + k] / quantum);
    std::memcpy(&out.q[3 * i], q, sizeof q);
    // lroundf of a value in 0..65535 (intensities are clamped to 0..1): trunc, then the half up.
    const float scaled = points.intensity[i] * 65535.0f;
    const auto whole = static_cast<std::uint16_t>(scaled);
    const auto stored_intensity =
        static_cast<std::uint16_t>(whole + (scaled - static_cast<float>(whole) >= 0.5f));
    out.intensity[i] = stored_intensity;
    AddStoredPoint(s, q, stored_intensity, quantum, m);
  }
  s.has_bbox = s.points > 0;
}

Result<std::vector<PointTile>> BuildBandTiles(const Band& band, const ScanInfo& scan,
                                              double quantum) {
  std::vector<PointTile> tiles;
  const std::uint32_t tile = scan.tile_size;
  const auto tile_col = static_cast<std::uint16_t>(band.first_column / tile);
  const bool colour = !band.rgb.empty();
  for (std::uint32_t row0 = 0; row0 < band.rows; row0 += tile) {
    const std::uint32_t height = std::min(tile, band.rows - row0);
    PointTile out;
    out.header = {{scan.id, kPointsLayer, static_cast<std::uint16_t>(row0 / tile), tile_col},
                  static_cast<std::uint16_t>(band.width),
                  static_cast<std::uint16_t>(height)};
    out.quantum = quantum;
    // The columns are sized first and filled by index (AppendPoint's work without its per-point
    // growth checks); a point too far from the tile's first is left to AppendPoint to report.
    std::size_t count = 0;
    for (std::uint32_t c = 0; c < band.width; ++c)
      for (std::uint32_t r = 0; r < height; ++r)
        count += band.returned[std::size_t{c} * band.rows + row0 + r];
    out.cells.resize(count);
    out.x.resize(count);
    out.y.resize(count);
    out.z.resize(count);
    out.intensity.resize(count);
    out.flags.assign(count, 0);
    if (colour) out.rgb.resize(3 * count);
    constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
    std::size_t k = 0;
    for (std::uint32_t r = 0; r < height; ++r) {
      for (std::uint32_t c = 0; c < band.width; ++c) {
        const std::size_t cell = std::size_t{c} * band.rows + row0 + r;
        if (!band.returned[cell]) continue;
        const std::int64_t* q = &band.q[3 * cell];
        if (k == 0) out.origin = {q[0], q[1], q[2]};
        const std::int64_t d[3] = {q[0] - out.origin[0], q[1] - out.origin[1],
                                   q[2] - out.origin[2]};
        if (std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) > kMax)
          return AppendPoint(out, q, r * band.width + c, 0, nullptr);  // its error
        out.cells[k] = r * band.width + c;
        out.x[k] = static_cast<std::int32_t>(d[0]);
        out.y[k] = static_cast<std::int32_t>(d[1]);
        out.z[k] = static_cast<std::int32_t>(d[2]);
        out.intensity[k] = band.intensity[cell];
        if (colour) std::memcpy(&out.rgb[3 * k], &band.rgb[3 * cell], 3);
        ++k;
      }
    }
    tiles.push_back(std::move(out));
  }
  return tiles;
}

LatticeBuilder::LatticeBuilder(const ScanInfo& scan, double quantum, std::uint32_t next_column,
                               const ScanStats& stats, const AngleEstimate& angles)
    : scan_(scan), quantum_(quantum), next_column_(next_column), stats_(stats), angles_(angles) {
  StartBand();
}

void LatticeBuilder::StartBand() {
  band_ = std::make_unique<Band>();
  if (complete()) return;
  band_->first_column = next_column_;
  band_->width = std::min(scan_.tile_size, scan_.columns - next_column_);
  band_->rows = scan_.rows;
  const std::size_t cells = std::size_t{band_->width} * scan_.rows;
  band_->q.resize(3 * cells);
  band_->intensity.resize(cells);
  band_->rgb.resize(scan_.has_colour ? 3 * cells : 0);
  band_->returned.resize(cells);
  filled_ = 0;
}

std::uint64_t LatticeBuilder::LinesToBandEnd() const {
  return std::uint64_t{band_->width} * scan_.rows - filled_;
}

void LatticeBuilder::SampleAngles(std::uint32_t column_in_band) {
  // Nominal angles (seed 000 §3.2: θ = atan2(y, x), φ = acos(z / r)) from every 8th row.
  const std::uint64_t column = next_column_ + column_in_band;
  bool azimuth_taken = false;
  for (std::uint32_t row = 0; row < scan_.rows; row += kRowSampling) {
    const std::size_t cell = std::size_t{column_in_band} * scan_.rows + row;
    if (!band_->returned[cell]) continue;
    const double x = static_cast<double>(band_->q[3 * cell]),
                 y = static_cast<double>(band_->q[3 * cell + 1]),
                 z = static_cast<double>(band_->q[3 * cell + 2]);
    const double r = std::sqrt(x * x + y * y + z * z);
    if (r == 0) continue;
    if (!azimuth_taken) {
      azimuth_taken = true;
      const double azimuth = std::atan2(y, x);
      if (angles_.first_column < 0) {
        angles_.first_column = angles_.last_column = static_cast<double>(column);
        angles_.first_azimuth = angles_.last_azimuth = azimuth;
      } else {
        angles_.sweep += WrapAngle(azimuth - angles_.last_azimuth);
        angles_.last_column = static_cast<double>(column);
        angles_.last_azimuth = azimuth;
      }
    }
    const double zenith = std::acos(std::clamp(z / r, -1.0, 1.0));
    const double rr = static_cast<double>(row);
    angles_.n += 1;
    angles_.sum_row += rr;
    angles_.sum_zenith += zenith;
    angles_.sum_row2 += rr * rr;
    angles_.sum_row_zenith += rr * zenith;
  }
}

Status LatticeBuilder::Add(const QuantizedPoints& points, std::unique_ptr<Band>& finished) {
  const std::size_t n = points.size();
  if (n > LinesToBandEnd()) return Status::Internal("points run past the open band");
  std::memcpy(&band_->q[3 * filled_], points.q.data(), 3 * n * sizeof(std::int64_t));
  std::memcpy(&band_->intensity[filled_], points.intensity.data(), n * sizeof(std::uint16_t));
  std::memcpy(&band_->returned[filled_], points.returned.data(), n);
  if (scan_.has_colour) std::memcpy(&band_->rgb[3 * filled_], points.rgb.data(), 3 * n);
  MergeStats(stats_, points.stats);
  // Sample each column once it is complete.
  const std::uint64_t rows = scan_.rows;
  const std::uint64_t before = filled_ / rows, after = (filled_ + n) / rows;
  filled_ += n;
  for (std::uint64_t column = before; column < after; ++column)
    SampleAngles(static_cast<std::uint32_t>(column));
  if (filled_ == std::uint64_t{band_->width} * rows) {
    next_column_ += band_->width;
    finished = std::move(band_);
    StartBand();
  }
  return Status::Ok();
}

ScanInfo LatticeBuilder::FinishedScan() const {
  ScanInfo scan = scan_;
  scan.stats = stats_;
  const AngleEstimate& a = angles_;
  if (a.last_column > a.first_column) {
    scan.azimuth_step = a.sweep / (a.last_column - a.first_column);
    scan.azimuth_start = WrapAngle(a.first_azimuth - a.first_column * scan.azimuth_step);
    const double turn = std::abs(scan.azimuth_step) * scan.columns;
    scan.azimuth_wraps = std::abs(turn - 2 * std::numbers::pi) <= 1.5 * std::abs(scan.azimuth_step);
  }
  const double denominator = a.n * a.sum_row2 - a.sum_row * a.sum_row;
  if (a.n >= 2 && denominator > 0) {
    scan.zenith_step = (a.n * a.sum_row_zenith - a.sum_row * a.sum_zenith) / denominator;
    scan.zenith_start = (a.sum_zenith - scan.zenith_step * a.sum_row) / a.n;
  }
  return scan;
}

}  // namespace asbuilt
