#include "algorithms/model/construct/reducer_search.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {

using model_geometry::E;
using model_geometry::V;

std::optional<double> FindReducerStart(const ReducerSearch& search, std::span<const Vec3> points) {
  const V o = E(search.origin), d = E(search.axis).normalized();
  const double lo = search.from - 0.05, hi = search.to + search.length + 0.05;
  std::vector<std::pair<double, double>> near;  // along the axis, radius
  for (const Vec3& p : points) {
    const V r = E(p) - o;
    const double t = r.dot(d);
    if (t < lo || t > hi) continue;
    const double rho = (r - t * d).norm();
    if (rho < search.small_radius - search.tolerance ||
        rho > search.large_radius + search.tolerance)
      continue;
    near.emplace_back(t, rho);
  }
  if (near.size() < search.min_points || search.to < search.from) return std::nullopt;
  const double slope = (search.small_radius - search.large_radius) / search.length;
  double best = search.from, best_cost = 1e300;
  for (double s = search.from; s <= search.to + 1e-9; s += 0.001) {
    double cost = 0;
    for (const auto& [t, rho] : near) {
      const double profile = t < s                   ? search.large_radius
                             : t > s + search.length ? search.small_radius
                                                     : search.large_radius + slope * (t - s);
      const double e = std::min(std::abs(rho - profile), search.tolerance);
      cost += e * e;
    }
    if (cost < best_cost) best_cost = cost, best = s;
  }
  return best;
}

}  // namespace asbuilt
