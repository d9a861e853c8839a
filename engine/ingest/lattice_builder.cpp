#include "engine/ingest/lattice_builder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace asbuilt {
namespace {

void Extend(std::array<double, 6>& box, bool& has, double x, double y, double z) {
  if (!has) {
    box = {x, y, z, x, y, z};
    has = true;
    return;
  }
  box[0] = std::min(box[0], x);
  box[1] = std::min(box[1], y);
  box[2] = std::min(box[2], z);
  box[3] = std::max(box[3], x);
  box[4] = std::max(box[4], y);
  box[5] = std::max(box[5], z);
}

double WrapAngle(double a) {
  while (a > std::numbers::pi)
    a -= 2 * std::numbers::pi;
  while (a <= -std::numbers::pi)
    a += 2 * std::numbers::pi;
  return a;
}

}  // namespace

LatticeBuilder::LatticeBuilder(const ScanInfo& scan, double quantum, std::uint32_t next_column,
                               const ScanStats& stats, const AngleEstimate& angles)
    : scan_(scan), quantum_(quantum), next_column_(next_column), stats_(stats), angles_(angles) {
  StartBand();
}

void LatticeBuilder::StartBand() {
  band_width_ = complete() ? 0 : std::min(scan_.tile_size, scan_.columns - next_column_);
  const std::size_t cells = std::size_t{band_width_} * scan_.rows;
  qx_.assign(cells, 0);
  qy_.assign(cells, 0);
  qz_.assign(cells, 0);
  intensity_.assign(cells, 0);
  rgb_.assign(scan_.has_colour ? 3 * cells : 0, 0);
  returned_.assign(cells, 0);
  filled_ = 0;
}

std::uint64_t LatticeBuilder::LinesToBandEnd() const {
  return std::uint64_t{band_width_} * scan_.rows - filled_;
}

Status LatticeBuilder::Add(const PtxPoints& points, std::vector<PointTile>& finished) {
  if (points.size() > LinesToBandEnd()) return Status::Internal("points run past the open band");
  const auto& m = scan_.pose;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::uint64_t cell = filled_ + i;
    if (!points.returned[i]) {
      ++stats_.no_return;
      continue;
    }
    const double x = points.xyz[3 * i], y = points.xyz[3 * i + 1], z = points.xyz[3 * i + 2];
    const std::int64_t qx = std::llround(x / quantum_), qy = std::llround(y / quantum_),
                       qz = std::llround(z / quantum_);
    qx_[cell] = qx;
    qy_[cell] = qy;
    qz_[cell] = qz;
    const auto stored_intensity =
        static_cast<std::uint16_t>(std::lround(points.intensity[i] * 65535.0f));
    intensity_[cell] = stored_intensity;
    if (scan_.has_colour)
      std::copy_n(points.rgb.begin() + static_cast<std::ptrdiff_t>(3 * i), 3,
                  rgb_.begin() + static_cast<std::ptrdiff_t>(3 * cell));
    returned_[cell] = 1;

    // Statistics from the stored (quantised) values, so they agree with what export returns.
    const double sx = static_cast<double>(qx) * quantum_, sy = static_cast<double>(qy) * quantum_,
                 sz = static_cast<double>(qz) * quantum_;
    const bool first = stats_.points == 0;
    bool world_has = !first;  // both boxes gain their first point together
    Extend(stats_.bbox_scanner, stats_.has_bbox, sx, sy, sz);
    Extend(stats_.bbox_world, world_has, m[0] * sx + m[1] * sy + m[2] * sz + m[3],
           m[4] * sx + m[5] * sy + m[6] * sz + m[7], m[8] * sx + m[9] * sy + m[10] * sz + m[11]);
    const float stored = static_cast<float>(stored_intensity) / 65535.0f;
    stats_.intensity_min = first ? stored : std::min(stats_.intensity_min, stored);
    stats_.intensity_max = first ? stored : std::max(stats_.intensity_max, stored);
    ++stats_.points;

    // Nominal angles (seed 000 §3.2: θ = atan2(y, x), φ = acos(z / r)), from a sample.
    const std::uint64_t column = next_column_ + cell / scan_.rows;
    const std::uint64_t row = cell % scan_.rows;
    const double r = std::sqrt(sx * sx + sy * sy + sz * sz);
    if (r > 0 && row % 8 == 0) {
      const double azimuth = std::atan2(sy, sx);
      if (angles_.first_column < 0) {
        angles_.first_column = angles_.last_column = static_cast<double>(column);
        angles_.first_azimuth = angles_.last_azimuth = azimuth;
      } else if (static_cast<double>(column) > angles_.last_column) {
        angles_.sweep += WrapAngle(azimuth - angles_.last_azimuth);
        angles_.last_column = static_cast<double>(column);
        angles_.last_azimuth = azimuth;
      }
      const double zenith = std::acos(std::clamp(sz / r, -1.0, 1.0));
      const double rr = static_cast<double>(row);
      angles_.n += 1;
      angles_.sum_row += rr;
      angles_.sum_zenith += zenith;
      angles_.sum_row2 += rr * rr;
      angles_.sum_row_zenith += rr * zenith;
    }
  }
  filled_ += points.size();
  if (filled_ == std::uint64_t{band_width_} * scan_.rows) {
    ASBUILT_RETURN_IF_ERROR(FlushBand(finished));
    next_column_ += band_width_;
    StartBand();
  }
  return Status::Ok();
}

Status LatticeBuilder::FlushBand(std::vector<PointTile>& finished) {
  const std::uint32_t tile = scan_.tile_size;
  const auto tile_col = static_cast<std::uint16_t>(next_column_ / tile);
  for (std::uint32_t row0 = 0; row0 < scan_.rows; row0 += tile) {
    const std::uint32_t height = std::min(tile, scan_.rows - row0);
    PointTile out;
    out.header = {{scan_.id, kPointsLayer, static_cast<std::uint16_t>(row0 / tile), tile_col},
                  static_cast<std::uint16_t>(band_width_),
                  static_cast<std::uint16_t>(height)};
    out.quantum = quantum_;
    bool have_origin = false;
    for (std::uint32_t r = 0; r < height; ++r) {
      for (std::uint32_t c = 0; c < band_width_; ++c) {
        const std::size_t cell = std::size_t{c} * scan_.rows + row0 + r;
        if (!returned_[cell]) continue;
        if (!have_origin) {
          out.origin = {qx_[cell], qy_[cell], qz_[cell]};
          have_origin = true;
        }
        const std::int64_t dx = qx_[cell] - out.origin[0], dy = qy_[cell] - out.origin[1],
                           dz = qz_[cell] - out.origin[2];
        constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) > kMax)
          return Status::BadInput("points of one tile lie more than " +
                                  std::to_string(static_cast<double>(kMax) * quantum_) +
                                  " m apart; use a coarser --quantum");
        out.cells.push_back(r * band_width_ + c);
        out.x.push_back(static_cast<std::int32_t>(dx));
        out.y.push_back(static_cast<std::int32_t>(dy));
        out.z.push_back(static_cast<std::int32_t>(dz));
        out.intensity.push_back(intensity_[cell]);
        out.flags.push_back(0);
        if (scan_.has_colour) out.rgb.insert(out.rgb.end(), &rgb_[3 * cell], &rgb_[3 * cell] + 3);
      }
    }
    finished.push_back(std::move(out));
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
