// Where a reducer sits between two coaxial pipes of two sizes, from the scan points there: the
// standard fitting (ASME B16.9 end-to-end H, both radii known) slid along the axis to the
// position its surface fits the points best. Why: detection's extents of the pipes either side
// stop short of the cone by unequal amounts (region growing stops at the crease), so the middle
// of the gap between them misplaces the fitting by centimetres; the cone holds a few hundred
// points, too few to seed, but enough to place a known shape along a known axis.
//
// Owns: the placement. The points near the axis (between the small radius less and the large
// radius plus `tolerance`) over the candidate starts' range and the fitting's length are scored
// for each start s (1 mm steps) by the truncated squared distance Σ min(|ρ − r_s(t)|, tolerance)²
// of their radius ρ to the profile r_s: the large radius before s, the cone over [s, s + H], the
// small radius after; the best s, or nullopt with fewer than `min_points` points.
// Complexity: O(points · starts).
// Thread-safety: pure function.
#pragma once

#include <optional>
#include <span>

#include "storage/feature.hpp"

namespace asbuilt {

struct ReducerSearch {
  Vec3 origin{}, axis{1, 0, 0};  // on the axis; unit, from the large end towards the small
  double large_radius = 0, small_radius = 0, length = 0;
  double from = 0, to = 0;  // the range of the fitting's start, along the axis from origin
  double tolerance = 0.01;
  std::size_t min_points = 30;
};

std::optional<double> FindReducerStart(const ReducerSearch& search, std::span<const Vec3> points);

}  // namespace asbuilt
