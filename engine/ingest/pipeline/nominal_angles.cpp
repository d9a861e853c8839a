#include "engine/ingest/pipeline/nominal_angles.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace asbuilt {
namespace {

double WrapAngle(double a) {
  while (a > std::numbers::pi)
    a -= 2 * std::numbers::pi;
  while (a <= -std::numbers::pi)
    a += 2 * std::numbers::pi;
  return a;
}

}  // namespace

NominalAngles::NominalAngles(std::uint32_t next_column, const AngleEstimate& folded, bool enabled)
    : enabled_(enabled), folded_(next_column), estimate_(folded) {}

void NominalAngles::Sample(std::uint32_t column, std::uint32_t row, const std::int64_t* q) {
  const auto x = static_cast<double>(q[0]), y = static_cast<double>(q[1]),
             z = static_cast<double>(q[2]);
  const double r = std::sqrt(x * x + y * y + z * z);
  if (r == 0) return;
  const std::size_t at = column - folded_;
  if (at >= pending_.size()) pending_.resize(at + 1);
  ColumnSample& first = pending_[at];
  if (row < first.row) first = {row, std::atan2(y, x)};
  const double zenith = std::acos(std::clamp(z / r, -1.0, 1.0));
  const double rr = row;
  AngleEstimate& a = estimate_;
  a.n += 1;
  a.sum_row += rr;
  a.sum_zenith += zenith;
  a.sum_row2 += rr * rr;
  a.sum_row_zenith += rr * zenith;
}

void NominalAngles::Fold(std::uint32_t end_column) {
  if (end_column <= folded_) return;
  AngleEstimate& a = estimate_;
  const std::size_t count = std::min<std::size_t>(end_column - folded_, pending_.size());
  for (std::size_t i = 0; i < count; ++i) {
    if (pending_[i].row == kNone) continue;
    const double column = static_cast<double>(folded_ + i), azimuth = pending_[i].azimuth;
    if (a.first_column < 0) {
      a.first_column = a.last_column = column;
      a.first_azimuth = a.last_azimuth = azimuth;
    } else {
      a.sweep += WrapAngle(azimuth - a.last_azimuth);
      a.last_column = column;
      a.last_azimuth = azimuth;
    }
  }
  pending_.erase(pending_.begin(), pending_.begin() + static_cast<std::ptrdiff_t>(count));
  folded_ = end_column;
}

void NominalAngles::Finish(ScanInfo& scan) const {
  const AngleEstimate& a = estimate_;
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
}

}  // namespace asbuilt
