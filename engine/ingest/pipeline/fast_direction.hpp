// Fast exact binning of points by direction: the cell of an AngularGrid and the bin of an
// AngularExtent that a point falls in, exactly as index/angular_grid.hpp computes them from
// DirectionOf (θ = atan2(y, x), φ = acos(z / r)), at the cost of cheap polynomial approximations.
//
// Owns: an approximate direction with a bounded error (one range reduction and a degree-7 odd
// polynomial for atan, used for both angles: φ = atan2(√(x²+y²), z)), and the rule that keeps the
// results exact: an approximate angle decides a cell or bin only when it lies farther than the
// error bound (plus rounding) from every boundary the reference computation could put it across;
// otherwise the point is computed with DirectionOf itself. So every result equals the reference
// bit for bit, and the library's atan2/acos run for a small fraction of the points (those within
// about 5e-7 rad of a cell edge, near the poles, or on the azimuth seam). Also ExtentPart: a
// thread's share of an AngularExtent (counts, exact extremes), merged in any order into the same
// extent, and its sample of directions for the scanner's step.
// Thread-safety: FastCells is immutable; an ExtentPart is filled by one thread.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "index/angular_grid.hpp"

namespace asbuilt {

// Largest difference between ApproxDirection's angles and DirectionOf's for the same point: the
// approximations are within 1.2e-7 rad of the true angles, DirectionOf's zenith (acos of a
// rounded z / r) within 6e-8 rad of the true one next to the poles and far closer elsewhere; the
// bound leaves a factor of almost three over their sum.
inline constexpr double kApproxDirectionError = 5e-7;

// Azimuth and zenith of (x, y, z) within kApproxDirectionError of DirectionOf's; false at the
// origin (where DirectionOf reports range 0).
bool ApproxDirection(double x, double y, double z, double& azimuth, double& zenith);

// The cell of a point of a grid, exactly grid.CellOf(DirectionOf(x, y, z)) for a point with a
// direction. REQUIRES: (x, y, z) is not the origin.
class FastCells {
 public:
  explicit FastCells(const AngularGrid& grid)
      : grid_(grid),
        inverse_azimuth_step_(1 / grid.azimuth_step()),
        inverse_zenith_step_(1 / grid.zenith_step()) {}
  std::optional<CellCoord> CellOf(double x, double y, double z) const;
  // How many points needed the exact computation on the calling thread (for tests and
  // profiles).
  static std::uint64_t exact_fallbacks();

 private:
  AngularGrid grid_;
  double inverse_azimuth_step_, inverse_zenith_step_;
};

// A thread's part of an AngularExtent: Add each point; Merge the parts (in any order: the same
// result); Finish into the extent. Counts need each point's exact 0.2° bin (a coarse approximation
// decides it away from bin edges). The azimuth extremes of each bin are kept as points, ordered
// exactly (the cross product of their integer quanta), so only the extremes' angles are computed
// at the end; the zenith extremes come from the few points whose coarse zenith is near the
// running ones. The extent is the one Add(BinOf(DirectionOf)) of every point gives, but for
// the azimuth extremes of a bin, which can differ from it by an ulp: collinear points compare
// equal by cross product and are ordered by their quanta, while atan2 of their rounded
// coordinates can differ in the last bit (harmless: AngularGrid::CellOf's edge slack covers it,
// and the result is the same in any order).
class ExtentPart {
 public:
  ExtentPart();
  // Adds the point of quanta q (scanner frame) at `quantum`, or returns false when it is the
  // origin (no direction).
  bool Add(const std::int64_t q[3], double quantum);
  void Merge(const ExtentPart& other);
  void Finish(AngularExtent& into) const;

 private:
  struct Extremes {  // of one azimuth bin column: the points of least and greatest azimuth
    std::int64_t low_x = 0, low_y = 0, high_x = 0, high_y = 0;
    double low_z = 0, high_z = 0;  // their z in metres (for the exact direction at the end)
    bool set = false;
  };
  struct ZenithPoint {  // a point of extreme zenith, with its exact direction and bin
    double zenith = 0, azimuth = 0;
    std::uint32_t bin = 0;
    bool set = false;
  };
  // Whether `a` should replace the current extreme `b` (unset: always). Among points of equal
  // zenith the one of smaller (azimuth, bin) wins, a total order, so the winner does not depend
  // on the order points arrive in (threads, chunks, merges): the winner's azimuth extends its
  // column, and collinear points of one zenith can differ in azimuth by an ulp.
  static bool LowerZenith(const ZenithPoint& a, const ZenithPoint& b);
  // Offers the point (bin `bin`, metres) to the extent's spacing sample
  // (index/angular_spacing.hpp).
  void Sample(std::uint32_t bin, double x, double y, double z);
  static bool HigherZenith(const ZenithPoint& a, const ZenithPoint& b);

  double quantum_ = 0;
  AngularExtent counts_;  // the counts only; Finish adds the extremes
  std::vector<Extremes> extremes_;
  ZenithPoint zenith_low_, zenith_high_;
  double approx_low_, approx_high_;  // approximate running zenith extremes
};

}  // namespace asbuilt
