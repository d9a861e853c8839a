// Automatic modelling's elbow legs (pipe_runs.hpp): at each pipe end, the pipe an elbow turns
// into, looked for in the points where detection found none. Seed 000 §5.3 builds an elbow from
// two pipes (Fig 11a); a tee's branch that turns at the top (the rack's four: an LR elbow to +x
// and a 1.5 m stub with a blind flange) had its stub undetected (a short cylinder of 290–460
// points between the rack's levels), so no elbow was made: the branch ran into the elbow
// (5.566 m against the port's 5.5) or stopped where its points did (5.28 m, the elbow hidden).
// Thread-safety: pure functions.
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <span>

#include "algorithms/model/construct/branch_search.hpp"
#include "algorithms/model/construct/pipe_runs.hpp"

namespace asbuilt::pipe_runs {
namespace {

// Where a leg (its axis from `meet` along `dir`, of `radius`, its points on the surface from
// `from` to `to` along it) ends: short of the first 1 cm bin past its first 0.1 m whose points
// inside the radius outnumber (and are 4 or more) those on it — a face across the axis, as a
// blind flange's outside face, which fills the disc and whose points at the pipe's radius would
// carry the leg through the flange (the rack's 150A stub at x = 28.73: to 28.75, a flange
// placed 22 mm past its own). The farthest point on the surface before it; `to` where none.
double FarEnd(const V& meet, const V& dir, double radius, double from, double to,
              std::span<const Vec3> points) {
  constexpr double kBin = 0.01, kTolerance = 0.006;
  const std::size_t bins = static_cast<std::size_t>((to - from) / kBin) + 2;
  std::vector<std::size_t> on(bins, 0), inside(bins, 0);
  std::vector<double> farthest(bins, -1e300);
  for (const Vec3& q : points) {
    const V r = E(q) - meet;
    const double h = r.dot(dir);
    if (h < from || h > to + kBin) continue;
    const double rho = (r - h * dir).norm();
    const std::size_t k = std::min(bins - 1, static_cast<std::size_t>((h - from) / kBin));
    if (std::abs(rho - radius) <= kTolerance) {
      ++on[k];
      farthest[k] = std::max(farthest[k], h);
    } else if (rho < radius - 2 * kTolerance) {
      ++inside[k];
    }
  }
  double end = -1e300;
  for (std::size_t k = 0; k < bins; ++k) {
    if (k * kBin >= 0.1 && inside[k] >= 4 && inside[k] > on[k]) return end > from ? end : to;
    end = std::max(end, farthest[k]);
  }
  return to;
}

}  // namespace

bool SearchElbowLegs(const std::vector<Segment>& segments, const StandardsCatalogue& catalogue,
                     const AutoModelOptions& options, const PointsInBox& points,
                     std::deque<ModelInputPrimitive>& found, Classified& classified,
                     AutoModel& model) {
  const std::size_t before = found.size();
  for (const Segment& s : segments) {
    if (s.sources.empty() || s.Length() < 0.3) continue;
    const auto fitting = FittingFor(catalogue, s.size);
    if (!fitting) continue;  // ductile iron: no bends in the catalogue (construct README)
    const double radius = 0.5 * s.size.outer_diameter, bend = fitting->elbow_long_radius;
    for (const bool at_b : {false, true}) {
      const V out = at_b ? s.Dir() : V(-s.Dir()), end = at_b ? s.b : s.a;
      // The stretch of the line where the axes of an elbow's pipes meet: from a little inside the
      // end (detection's extent may take in the elbow's first points) to its tangent and the
      // joint gap past it (the elbow and the leg's first metre hidden).
      constexpr double kBack = 0.1;
      BranchSearch search;
      const V origin = end - kBack * out;
      search.origin = A(origin);
      search.axis = A(out);
      search.length = kBack + bend + options.max_joint_gap;
      search.run_radius = radius;
      // Past the elbow's own points (within its bend radius of the line, its far port at it).
      search.inner_radius = bend + 0.03;
      // Seeds within 2 m of the line; the leg's points fitted out to 6 m (a riser's whole seen
      // length places its axis: fitted over its top 2.2 m, the rack's line 11 riser leant 7 mm
      // over the 6.3 m to its foot).
      search.reach = bend + 2.0;
      search.max_length = bend + 6.0;
      search.fixed_radius = true;
      search.axis_tolerance = Tolerance(options, s.size.outer_diameter);
      const double margin = search.reach + 0.1;
      const V far = origin + search.length * out;
      const V lo = origin.cwiseMin(far) - V::Constant(margin),
              hi = origin.cwiseMax(far) + V::Constant(margin);
      const std::vector<Vec3> near =
          OutsideOtherSegments(segments, s, points(A(lo), A(hi)), lo, hi);
      for (const Branch& leg : FindBranches(search, near)) {
        const auto size =
            SnapPipeDiameter(catalogue, leg.diameter, options.construct.snap_tolerance);
        if (!size.ok() || size->dn != s.size.dn) continue;  // an elbow joins one size
        const V meet = origin + leg.at * out, dir = E(leg.direction);
        const V mid = meet + 0.5 * (leg.from + leg.to) * dir;
        // A pipe on this axis already (the line's own elbow with both pipes detected, a run
        // the end tees into): the joint is known.
        if (AxisHeld(segments, mid, dir, 0.5 * (leg.to - leg.from) + options.max_run_gap, options))
          continue;
        const ModelInputPrimitive p = CylinderOfPoints(
            s, meet, dir, leg.diameter, leg.from,
            FarEnd(meet, dir, 0.5 * leg.diameter, leg.from, leg.to, near), leg.points);
        found.push_back(p);
        classified.pipes.emplace_back(&found.back(), *size);
        ++model.counts.elbow_legs_found;
        break;  // one elbow at an end
      }
    }
  }
  return found.size() > before;
}

}  // namespace asbuilt::pipe_runs
