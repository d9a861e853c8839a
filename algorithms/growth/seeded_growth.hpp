// Seeded growth (seed 000 §4.3, Fig. 9; §5.2 for the snap): the user's seed region → its points
// → a fitted base surface → growth over a neighbourhood (SurfaceGrower, surface_grower.hpp) →
// the final fit and, for cylinders when asked, the standard-size snap (algorithms/snap_fit.hpp).
// The same over the lattice and over the mesh (neighbourhood.hpp).
//
// Owns: the seed fit, the type selection and the snap.
//   - A given type: fitted to the seed's usable points (cold), grown up to `max_points` (not at
//     all without `grow`: then only the final fit on the seed's points within the tolerance).
//   - `auto`: plane, cylinder, sphere and cone are each fitted to the seed and grown to a trial
//     size (20 000 points), undone in between; a type whose seed fit takes fewer than half the
//     seed's points as inliers is no candidate, nor is a cylinder, sphere or cone whose radius
//     exceeds 20 × the seed's extent (a plane in disguise: a huge radius bends a little to take
//     in more noise). Types compete in the order plane, cylinder, sphere, cone by TrialBeats
//     (surface_grower.hpp, the rule of automatic detection): a more complex type wins by a tenth
//     more points, or on as many by a residual scale under 0.8 × — a plane strip along a large
//     pipe reaches the trial size as the cylinder does. The winner is grown in full when it
//     reached the trial size.
//     Without growth: the simplest type whose seed RMS is within 20 % of the best.
//   - The snap refits the region's uniform sample with the nearest standard radius.
// Why trial growth decides and not the seed's residuals: on a small seed a cylinder of huge
// radius fits a plane's noise as well as the plane does; the surface that keeps growing is the
// one the points lie on.
// Observed: with `observer`, every region as it grows and the one returned (a final step).
// Memory: the grower's (one region and its sample at a time).
// Thread-safety: one thread per neighbourhood.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <vector>

#include "algorithms/growth/neighbourhood.hpp"
#include "algorithms/growth/surface_grower.hpp"
#include "algorithms/snap_fit.hpp"

namespace asbuilt {

struct SeededGrowthOptions {
  std::optional<PrimitiveType> type;  // none: auto
  GrowthRules rules;
  bool grow = true;
  std::uint64_t max_points = 20'000'000;
  std::optional<SnapOptions> snap;  // cylinders: snap to a standard size
  // Told as each region (every trial of `auto`'s) grows, then of the region returned, as a final
  // step (growth_observer.hpp); nullptr: nobody. It may stop the fit (kCancelled).
  const GrowthObserver* observer = nullptr;
};

struct SeededGrowth {
  FitResult seed_fit;  // on the seed's usable points
  FitResult fit;       // on the grown region's sample
  std::optional<SnappedFit> snapped;
  std::vector<SurfacePoint> points;  // the region, in the order grown
  int refits = 0;
  bool drifted = false;  // growth stopped where a refit's scale jumped (surface_grower.hpp)
  double distance_tolerance = 0;
  // Cylinders and cones: the least and greatest axial coordinate (along the final surface's
  // axis_dir from its axis_point) of the region's fit sample, i.e. where the points end along the
  // axis, as detection reports a primitive's `axial_extent` (a pipe is cut there).
  std::optional<std::array<double, 2>> axial_extent;
};

// Grows a base surface from the points of `seed` cells over `neighbourhood`. kInvalidArgument
// when the seed holds no usable point, too few for the type, or no type fits it; errors of the
// neighbourhood otherwise.
Result<SeededGrowth> GrowFromSeed(GrowthNeighbourhood& neighbourhood,
                                  std::span<const CellCoord> seed,
                                  const SeededGrowthOptions& options);

}  // namespace asbuilt
