// Fast exact binning of points by direction: the cell of an AngularGrid and the bin of an
// AngularExtent that a point falls in, exactly as index/angular_grid.hpp computes them from
// DirectionOf (θ = atan2(y, x), φ = acos(z / r)), at the cost of cheap polynomial approximations.
//
// Owns: an approximate direction with a bounded error (one range reduction and a degree-11 odd
// polynomial for atan, used for both angles: φ = atan2(√(x²+y²), z)), and the rule that keeps the
// results exact: an approximate angle decides a cell or bin only when it lies farther than the
// error bound (plus rounding) from every boundary the reference computation could put it across;
// otherwise the point is computed with DirectionOf itself. So every result equals the reference
// bit for bit, and the library's atan2/acos run for a small fraction of the points (those within
// about 2e-7 rad of a cell edge, near the poles, or on the azimuth seam). Also ExtentPart: a
// thread's share of an AngularExtent (counts, exact extremes), merged in any order into the same
// extent.
// Thread-safety: FastCells is immutable; an ExtentPart is filled by one thread.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "index/angular_grid.hpp"

namespace asbuilt {

// Largest difference between ApproxDirection's angles and DirectionOf's for the same point: the
// approximations are within 2e-10 rad of the true angles, DirectionOf's zenith (acos of a
// rounded z / r) within 6e-8 rad of the true one next to the poles and far closer elsewhere; the
// bound leaves more than a factor of three over their sum.
inline constexpr double kApproxDirectionError = 2e-7;

// Azimuth and zenith of (x, y, z) within kApproxDirectionError of DirectionOf's; false at the
// origin (where DirectionOf reports range 0).
bool ApproxDirection(double x, double y, double z, double& azimuth, double& zenith);

// The cell of a point of a grid, exactly grid.CellOf(DirectionOf(x, y, z)) for a point with a
// direction. REQUIRES: (x, y, z) is not the origin.
class FastCells {
 public:
  explicit FastCells(const AngularGrid& grid) : grid_(grid) {}
  std::optional<CellCoord> CellOf(double x, double y, double z) const;
  // How many points needed the exact computation (for tests and profiles).
  static std::uint64_t exact_fallbacks();

 private:
  AngularGrid grid_;
};

// A thread's part of an AngularExtent: Add each point; Merge the parts (any order, same result).
class ExtentPart {
 public:
  ExtentPart();
  // Adds (x, y, z), or returns false when it is the origin (no direction).
  bool Add(double x, double y, double z);
  // Adds everything `other` holds to `into`.
  void MergeInto(AngularExtent& into) const;

 private:
  AngularExtent extent_;
  // Approximate running extremes: a point needs its exact angles only when its approximate ones
  // come within twice the error bound of them (it might be an extreme).
  std::vector<double> azimuth_low_, azimuth_high_;
  double zenith_low_, zenith_high_;
};

}  // namespace asbuilt
