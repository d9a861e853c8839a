#include "algorithms/registration/model_view.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace asbuilt {
namespace {

// Direction bins about the eye: azimuth × polar angle, `bin` radians each.
struct Bins {
  int columns = 0, rows = 0;
  double bin = 0;
  std::vector<float> nearest;
  explicit Bins(double bin_degrees) : bin(bin_degrees * std::numbers::pi / 180) {
    columns = static_cast<int>(std::ceil(2 * std::numbers::pi / bin));
    rows = static_cast<int>(std::ceil(std::numbers::pi / bin));
    nearest.assign(std::size_t(columns) * std::size_t(rows), std::numeric_limits<float>::max());
  }
  // The bin of a direction, and the range.
  std::pair<int, int> Cell(const Vec3& d) const {
    const double azimuth = std::atan2(d[1], d[0]) + std::numbers::pi;
    const double polar = std::acos(std::clamp(d[2] / std::hypot(d[0], d[1], d[2]), -1.0, 1.0));
    return {std::min(columns - 1, static_cast<int>(azimuth / bin)),
            std::min(rows - 1, static_cast<int>(polar / bin))};
  }
  float& At(int c, int r) {
    return nearest[std::size_t(r) * std::size_t(columns) + std::size_t(c)];
  }
  // The least and the greatest of the nearest ranges over the 3 × 3 neighbourhood (azimuth
  // wraps); the greatest is infinite where a bin of it holds nothing (the model's silhouette).
  std::pair<float, float> Span(int c, int r) {
    float lo = std::numeric_limits<float>::max(), hi = 0;
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        const int rr = r + dr;
        const float v = rr < 0 || rr >= rows ? std::numeric_limits<float>::max()
                                             : At((c + dc + columns) % columns, rr);
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
    return {lo, hi};
  }
};

Vec3 Offset(const Vec3f& p, const Vec3& eye) {
  return {p[0] - eye[0], p[1] - eye[1], p[2] - eye[2]};
}

}  // namespace

ModelAgreement AgreementOf(const ScanCloud& model, const ScanCloud& scan,
                           const RigidTransform& pose, const ModelViewOptions& o) {
  Bins bins(o.bin_degrees);
  const Vec3& eye = pose.translation;
  for (const Vec3f& p : model.points) {
    const Vec3 d = Offset(p, eye);
    const float range = static_cast<float>(std::hypot(d[0], d[1], d[2]));
    if (!(range > 0)) continue;
    const auto [c, r] = bins.Cell(d);
    bins.At(c, r) = std::min(bins.At(c, r), range);
  }
  ModelAgreement out;
  for (const Vec3f& p : scan.points) {
    const Vec3 d = Rotate(pose, {p[0], p[1], p[2]});  // from the scanner, in the model frame
    const double range = std::hypot(d[0], d[1], d[2]);
    if (!(range > 0) || (o.max_range > 0 && range > o.max_range)) continue;
    const auto [c, r] = bins.Cell(d);
    // In front of the nearest range about the ray, behind the farthest of them: a grazing face or
    // a depth step within the neighbourhood is neither.
    const auto [lo, hi] = bins.Span(c, r);
    if (lo == std::numeric_limits<float>::max()) continue;  // no model this way
    ++out.in_view;
    const double tolerance = std::max(o.depth_tolerance, o.depth_fraction * range);
    if (range < lo - tolerance)
      ++out.in_front;
    else if (range > hi + tolerance)
      ++out.behind;
    else
      ++out.agree;
  }
  return out;
}

}  // namespace asbuilt
