#include "algorithms/registration/plane_lines.hpp"

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <map>

#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

using vec3::Cross;
using vec3::Dot;

// Whether the line x + s·d passes within `margin` of the box (slab test on the enlarged box).
bool LineMeetsBox(const Vec3& x, const Vec3& d, const std::array<double, 6>& box, double margin) {
  double lo = -1e300, hi = 1e300;
  for (int c = 0; c < 3; ++c) {
    const double a = box[c] - margin, b = box[c + 3] + margin;
    if (std::abs(d[c]) < 1e-12) {
      if (x[c] < a || x[c] > b) return false;
      continue;
    }
    double t0 = (a - x[c]) / d[c], t1 = (b - x[c]) / d[c];
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  return lo <= hi;
}

// Per bin of the line parameter (bin side = the support's cell), the least and greatest parameter
// of the support's voxels within `distance` of the line.
std::map<std::int64_t, std::pair<double, double>> Bins(const PlaneSupport& support, const Vec3& x,
                                                       const Vec3& d, double distance, double bin) {
  std::map<std::int64_t, std::pair<double, double>> bins;
  for (const std::uint64_t key : support.voxels) {
    const Vec3 c = support.Centre(key);
    const Vec3 r{c[0] - x[0], c[1] - x[1], c[2] - x[2]};
    const double s = Dot(r, d);
    const Vec3 off{r[0] - s * d[0], r[1] - s * d[1], r[2] - s * d[2]};
    if (Dot(off, off) > distance * distance) continue;
    const auto k = static_cast<std::int64_t>(std::floor(s / bin));
    auto [it, added] = bins.try_emplace(k, s, s);
    if (!added) {
      it->second.first = std::min(it->second.first, s);
      it->second.second = std::max(it->second.second, s);
    }
  }
  return bins;
}

}  // namespace

std::optional<PlaneLine> IntersectPlanes(const SupportedPlane& a, const SupportedPlane& b) {
  const Vec3 u = Cross(a.normal, b.normal);
  const double uu = Dot(u, u);
  if (!(uu > 1e-16)) return std::nullopt;
  // The point on both planes nearest the origin: in the span of the normals, so ⟂ u.
  const Vec3 p = Cross(b.normal, u), q = Cross(u, a.normal);
  PlaneLine line;
  for (int c = 0; c < 3; ++c) {
    line.point[c] = (-a.offset * p[c] - b.offset * q[c]) / uu;
    line.direction[c] = u[c] / std::sqrt(uu);
  }
  line.start = line.end = line.point;
  line.angle_degrees = std::acos(std::clamp(Dot(a.normal, b.normal), -1.0, 1.0)) * 180 / M_PI;
  return line;
}

Result<PlaneLines> FindPlaneLines(std::span<const SupportedPlane> planes,
                                  std::span<const PlaneSupport> supports,
                                  const PlaneLineOptions& options) {
  if (planes.size() != supports.size())
    return Status::InvalidArgument("every plane needs its support");
  if (!(options.min_angle_degrees > 0 && options.min_angle_degrees < 90))
    return Status::InvalidArgument("the lines' least angle must lie in (0, 90) degrees");
  if (!(options.support_distance > 0))
    return Status::InvalidArgument("the support distance must be positive");
  PlaneLines result;
  for (std::uint32_t i = 0; i < planes.size(); ++i)
    for (std::uint32_t j = i + 1; j < planes.size(); ++j) {
      auto line = IntersectPlanes(planes[i], planes[j]);
      if (!line || line->angle_degrees < options.min_angle_degrees ||
          line->angle_degrees > 180 - options.min_angle_degrees)
        continue;
      ++result.pairs;
      const double margin = options.support_distance + supports[i].cell + supports[j].cell;
      if (!LineMeetsBox(line->point, line->direction, planes[i].bbox, margin) ||
          !LineMeetsBox(line->point, line->direction, planes[j].bbox, margin)) {
        ++result.unsupported;
        continue;
      }
      const double bin = std::max(supports[i].cell, supports[j].cell);
      const auto a = Bins(supports[i], line->point, line->direction, options.support_distance, bin);
      const auto b = Bins(supports[j], line->point, line->direction, options.support_distance, bin);
      double lo = 1e300, hi = -1e300;
      for (const auto& [k, range] : a) {
        for (std::int64_t n = k - 1; n <= k + 1; ++n) {
          const auto it = b.find(n);
          if (it == b.end()) continue;
          lo = std::min({lo, range.first, it->second.first});
          hi = std::max({hi, range.second, it->second.second});
        }
      }
      if (lo > hi) {
        ++result.unsupported;
        continue;
      }
      if (hi - lo < options.min_length) {
        ++result.short_dropped;
        continue;
      }
      for (int c = 0; c < 3; ++c) {
        line->start[c] = line->point[c] + lo * line->direction[c];
        line->end[c] = line->point[c] + hi * line->direction[c];
      }
      line->plane_a = i;
      line->plane_b = j;
      result.lines.push_back(*line);
    }
  return result;
}

}  // namespace asbuilt
