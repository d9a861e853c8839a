// The lines where planes meet (seed 001 §4.3.1, "we intersect the calculated planes using the
// approach proposed also by Chen and Chen"), clipped to where both planes are supported.
//
// Owns: intersecting pairs of planes and clipping. Two planes whose normals are at least
// min_angle_degrees apart (and at most 180° − that: two faces of a thin wall are parallel) meet in
// the line with direction n_a × n_b normalised through the point nearest the origin (seed 001's
// a_n, x_n). Each plane's support voxels (plane_accumulator.hpp) within `support_distance` of the
// line are projected onto it and binned at the support's cell; the line keeps the bins that both
// planes cover (a bin of one plane counts for its neighbours too, so supports offset by half a cell
// still meet) and runs from the first such bin to the last. A pair with no common bin has no line:
// two planes whose supports never come near their intersection (a floor and a far wall's plane)
// are not an edge of the scene. Why voxels and not the points: a plane of millions of points is
// supported by some thousands of voxels, so every pair is tested in bounded memory and time.
// Thread-safety: a pure function.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "algorithms/registration/plane_accumulator.hpp"
#include "algorithms/registration/registration_types.hpp"

namespace asbuilt {

struct PlaneLineOptions {
  double min_angle_degrees =
      20;  // between the normals: lines of nearly parallel planes are ill-posed
  double support_distance = 0.25;  // metres: how near the line a plane's support counts
  double min_length = 0;           // metres: shorter supported segments are dropped
};

struct PlaneLines {
  std::vector<PlaneLine> lines;     // by plane_a, then plane_b
  std::uint64_t pairs = 0;          // of planes at min_angle or more
  std::uint64_t unsupported = 0;    // of those, with no common support near the line (dropped)
  std::uint64_t short_dropped = 0;  // of those, shorter than min_length
};

// The lines of every pair of `planes`; `supports[i]` is planes[i]'s. kInvalidArgument when the
// spans differ in length or the options are out of range.
Result<PlaneLines> FindPlaneLines(std::span<const SupportedPlane> planes,
                                  std::span<const PlaneSupport> supports,
                                  const PlaneLineOptions& options = {});

// The line where two planes meet (clipped to nothing: start = end = point); nullopt when their
// normals are parallel.
std::optional<PlaneLine> IntersectPlanes(const SupportedPlane& a, const SupportedPlane& b);

}  // namespace asbuilt
