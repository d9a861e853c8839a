#include "algorithms/model/construct/flange_search.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::E;
using model_geometry::V;

}  // namespace

double AngularCoverage(std::vector<double>& angles) {
  if (angles.size() < 2) return 0;
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2 * std::numbers::pi - angles.back();
  for (std::size_t i = 1; i < angles.size(); ++i)
    gap = std::max(gap, angles[i] - angles[i - 1]);
  return 2 * std::numbers::pi - gap;
}

std::vector<Rim> FindRims(const RimSearch& search, std::span<const Vec3> points) {
  const V o = E(search.origin), d = E(search.axis).normalized();
  const V u = d.unitOrthogonal(), w = d.cross(u);
  const double bin = std::max(0.005, search.thickness / 3);
  const double lo = -search.reach, hi = search.length + search.reach;
  const std::size_t bins = static_cast<std::size_t>(std::ceil((hi - lo) / bin)) + 1;
  std::vector<std::vector<double>> angles(bins);
  for (const Vec3& p : points) {
    const V r = E(p) - o;
    const double t = r.dot(d);
    if (t < lo || t > hi) continue;
    const V radial = r - t * d;
    if (std::abs(radial.norm() - search.rim_radius) > search.tolerance) continue;
    angles[static_cast<std::size_t>((t - lo) / bin)].push_back(
        std::atan2(radial.dot(w), radial.dot(u)));
  }
  // Runs of occupied bins; a rim is one no longer than a pair of flanges back to back.
  std::vector<Rim> rims;
  const double longest =
      2 * search.thickness + search.tolerance + 2 * bin + search.silhouette_spread;
  for (std::size_t b = 0; b < bins;) {
    if (angles[b].empty()) {
      ++b;
      continue;
    }
    // A run goes on over one empty bin (a sparse rim at range) but not two.
    std::size_t e = b;
    std::vector<double> run;
    while (e < bins && (!angles[e].empty() || (e + 1 < bins && !angles[e + 1].empty()))) {
      run.insert(run.end(), angles[e].begin(), angles[e].end());
      ++e;
    }
    const double from = lo + b * bin, to = lo + e * bin;
    Rim rim{from, to, run.size(), 0};
    rim.coverage = AngularCoverage(run);
    if (to - from <= longest && rim.points >= search.min_points &&
        rim.coverage >= search.min_coverage)
      rims.push_back(rim);
    b = e;
  }
  return rims;
}

}  // namespace asbuilt
