// Tee branches found on a modelled run from the scan points around it: a model-driven check of
// the hypothesis "a branch leaves this run here" where detection did not seed the branch's
// cylinder (a branch is a short cylinder, a few hundred points at range, which detection's seed
// windows miss next to the run and the steel around it).
//
// Owns: the branch test. Points outside the run (farther from its axis than `inner_radius`, so
// neither the run's surface, its shoes nor its flange rims) and within `reach` of it are binned by
// their position along the run and their direction about it; each bin holding points, most first,
// that is a peak along the run (a branch crosses a few bins; a parallel pipe or a wall fills them
// all, twice the points of the bins three away at least) seeds a hypothesis: a cylinder from the
// run's axis at the bin's position, radial in the bin's mean direction, of the run's radius. Its
// points (those near that line, out from the run) are fitted (algorithms/primitive_fit.hpp, robust,
// free radius, from the hypothesis), and the fit is a branch when its residual is under `max_rms`,
// its axis meets the run's inside it (within `axis_tolerance`) at a right angle (within 5°), its
// radius is the run's or smaller, and its points within `tolerance` of the fitted surface number
// `min_points` or more, cover `min_coverage` about its axis (a plane or an edge of steel fitted by
// a cylinder covers a narrow sector) and run out `min_length` along it. Complexity: O(points) per
// hypothesis, at most `max_hypotheses` of them. Thread-safety: pure function.
#pragma once

#include <span>
#include <vector>

#include "storage/feature.hpp"

namespace asbuilt {

struct BranchSearch {
  Vec3 origin{}, axis{1, 0, 0};  // the run's axis (unit)
  double length = 0;             // of the run along the axis from origin
  double run_radius = 0;
  double inner_radius = 0;  // points nearer the run's axis than this are the run's own
  double reach = 1.0;       // metres from the run's axis
  double axis_tolerance = 0.01;
  double tolerance = 0.006;  // radial, metres
  std::size_t min_points = 60;
  double min_coverage = 1.15;  // radians (66°): a station sees half a branch, less at a slant
  double min_length = 0.1;     // metres along the branch
  double max_length = 1.5;     // its points are looked for this far from the run's axis
  double max_rms = 0.003;      // metres: the fit's residual over its inliers
  // Fit at run_radius, not a free radius: a pipe an elbow turns into is of the end's size, and
  // seen from one side (the rack's 150A stub over 138°) a free fit came out 7 mm small.
  bool fixed_radius = false;
  int max_hypotheses = 80;
};

struct Branch {
  double at = 0;            // where its axis meets the run's, along the run from origin
  Vec3 direction{};         // unit, away from the run
  double diameter = 0;      // fitted
  double from = 0, to = 0;  // its points' extent along the branch from the run's axis
  std::size_t points = 0;
  double coverage = 0;  // radians about the branch's axis
};

// The branches off the run, by position along it.
std::vector<Branch> FindBranches(const BranchSearch& search, std::span<const Vec3> points);

}  // namespace asbuilt
