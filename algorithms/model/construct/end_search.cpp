#include "algorithms/model/construct/end_search.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <vector>

#include "algorithms/model/construct/flange_search.hpp"
#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::E;
using model_geometry::V;

struct Bin {
  std::vector<double> angles;  // of the points on the pipe's surface, about the axis
  std::size_t inside = 0;      // points well inside the pipe's radius
  std::vector<double> collar;  // angles of the points just outside it (a flange's face, a rim)
  double collar_from = 1e300;  // along the axis, the nearest of those
  std::vector<double> along;   // along the axis, of the points on the surface
};

}  // namespace

double FindEndExtension(const EndSearch& search, std::span<const Vec3> points) {
  if (search.bin <= 0 || search.reach <= 0) return 0;
  const V o = E(search.end), d = E(search.outward).normalized();
  const V u = d.unitOrthogonal(), w = d.cross(u);
  const std::size_t bins = static_cast<std::size_t>(std::ceil(search.reach / search.bin));
  std::vector<Bin> bin(bins);
  const double collar =
      search.collar_radius > search.radius ? search.collar_radius : search.radius + 0.05;
  for (const Vec3& p : points) {
    const V r = E(p) - o;
    const double t = r.dot(d);
    if (t <= 0 || t >= search.reach) continue;
    Bin& b = bin[std::min(bins - 1, static_cast<std::size_t>(t / search.bin))];
    const V radial = r - t * d;
    const double rho = radial.norm();
    if (std::abs(rho - search.radius) <= search.tolerance) {
      b.angles.push_back(std::atan2(radial.dot(w), radial.dot(u)));
      b.along.push_back(t);
    } else if (rho < search.radius - 2 * search.tolerance) {
      ++b.inside;
    } else if (rho > search.radius + 2 * search.tolerance && rho <= collar) {
      b.collar.push_back(std::atan2(radial.dot(w), radial.dot(u)));
      b.collar_from = std::min(b.collar_from, t);
    }
  }
  double taken = 0;  // the end so far, along the axis
  double run_from = -1, run_farthest = 0;
  int off = 0;  // bins off the pipe in a row: a run goes on over one (a sparse strip), not two
  for (std::size_t k = 0; k < bins; ++k) {
    Bin& b = bin[k];
    if (b.inside > b.angles.size() && b.inside >= search.min_bin_points) break;
    if (b.collar.size() >= search.min_bin_points &&
        CoverageLeavingOneOut(b.collar) >= search.min_collar_coverage) {
      // The pipe reaches the collar's face: the points of a run going on up to it.
      if (run_from >= 0 && off == 0)
        for (double t : b.along)
          if (t < b.collar_from && t - run_from >= search.min_run) taken = std::max(taken, t);
      break;
    }
    const bool on = b.angles.size() >= search.min_bin_points &&
                    AngularCoverage(b.angles) >= search.min_bin_coverage;
    const double from = k * search.bin;
    if (!on) {
      if (++off >= 2) run_from = -1;
      if (from - taken > search.max_gap) break;
      continue;
    }
    off = 0;
    if (run_from < 0) {
      if (from - taken > search.max_gap) break;
      run_from = from;
    }
    run_farthest = *std::max_element(b.along.begin(), b.along.end());
    if (run_farthest - run_from >= search.min_run) taken = run_farthest;
  }
  return taken;
}

}  // namespace asbuilt
