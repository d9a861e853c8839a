// AngularGrid: the azimuth/zenith lattice that unstructured points are binned into, and how its
// extent and resolution are fitted to a point set.
//
// Owns: direction of a point (seed 000 §3.2: θ = atan2(y, x), φ = acos(z / r)), direction ↔ cell
// (column ↔ azimuth increasing with the column, row ↔ zenith increasing with the row, so row 0 is
// the top of the scan), and AngularExtent, a bounded summary of a point set's directions (counts
// in 0.2° bins over the whole sphere, about 6.5 MB) from which FitAngularGrid chooses the grid.
// Cell (c, r) covers azimuth [azimuth_start + c·Δθ, + Δθ) and zenith [zenith_start + r·Δφ, + Δφ).
// A grid that spans a full turn wraps: its columns close the circle exactly.
// Thread-safety: AngularGrid is an immutable value; an AngularExtent is filled by one thread.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "index/angular_spacing.hpp"
#include "index/tile_grid.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct Direction {
  double azimuth = 0;  // θ in (-π, π]
  double zenith = 0;   // φ in [0, π]
  double range = 0;    // r
};

// The direction of (x, y, z) seen from the origin; range 0 (azimuth and zenith 0) at the origin.
Direction DirectionOf(double x, double y, double z);

class AngularGrid {
 public:
  // kInvalidArgument unless the steps are positive and finite, the counts are positive and the
  // zenith band stays inside [0, π] (within one step). With `wraps`, columns × azimuth_step must
  // be 2π (within 1e-9 relative).
  static Result<AngularGrid> Create(double azimuth_start, double azimuth_step,
                                    std::uint32_t columns, double zenith_start, double zenith_step,
                                    std::uint32_t rows, bool wraps);

  // The cell holding the direction, or none outside the grid. Directions exactly on the far
  // edge (the last cell's upper bound, within a millionth of a step) belong to the last cell.
  std::optional<CellCoord> CellOf(double azimuth, double zenith) const;
  // The direction at the centre of a cell (azimuth wrapped into (-π, π]).
  // REQUIRES: cell inside the grid.
  Direction CentreOf(CellCoord cell) const;

  double azimuth_start() const { return azimuth_start_; }
  double azimuth_step() const { return azimuth_step_; }
  double zenith_start() const { return zenith_start_; }
  double zenith_step() const { return zenith_step_; }
  std::uint32_t columns() const { return columns_; }
  std::uint32_t rows() const { return rows_; }
  bool wraps() const { return wraps_; }

 private:
  double azimuth_start_ = 0, azimuth_step_ = 0, zenith_start_ = 0, zenith_step_ = 0;
  std::uint32_t columns_ = 0, rows_ = 0;
  bool wraps_ = false;
};

// Summary of the directions of a point set, for FitAngularGrid.
class AngularExtent {
 public:
  static constexpr std::uint32_t kAzimuthBins = 1800;  // 0.2° each
  static constexpr std::uint32_t kZenithBins = 900;

  AngularExtent();
  // The bin of a direction, as Add takes it; pure, so callers may compute it in parallel.
  static std::uint32_t BinOf(double azimuth, double zenith);
  // Counts the direction, extends the extremes and offers it to the spacing sample (as exact).
  void Add(std::uint32_t bin, double azimuth, double zenith);
  // Add in two parts, for extents filled in parts (engine/ingest/pipeline/fast_direction.hpp):
  // Count a point in its bin; Extend by a point's exact angles (needed only for the points that may
  // be extremes; extending by any point of the set more than once changes nothing).
  void Count(std::uint32_t bin) {
    ++counts_[bin];
    ++count_;
  }
  void Extend(std::uint32_t azimuth_bin, double azimuth, double zenith);
  // Adds the points of `other`: the same extent whatever the order of the merges.
  void Merge(const AngularExtent& other);

  std::uint64_t count() const { return count_; }
  // The directions sampled for the scanner's step (Add offers every direction; parts filled by
  // Count and Extend offer theirs here).
  SpacingSample& spacing() { return spacing_; }
  const SpacingSample& spacing() const { return spacing_; }

 private:
  friend Result<AngularGrid> FitAngularGrid(const AngularExtent&, double, std::uint32_t);
  std::vector<std::uint32_t> counts_;              // zenith-major: bin = zb * kAzimuthBins + ab
  std::vector<double> azimuth_min_, azimuth_max_;  // exact extremes per azimuth bin column
  double zenith_min_ = 0, zenith_max_ = 0;
  std::uint64_t count_ = 0;
  SpacingSample spacing_;
};

// Chooses the grid for the directions in `extent`.
// Extent: zenith from the smallest to the largest zenith seen; azimuth over the smallest arc that
// holds every point (the complement of the largest run of empty 0.2° azimuth bins), or the full
// turn (a wrapping grid starting at -π) when that run is no wider than two cells.
// Resolution: `step` radians when positive (square cells starting at the extremes). Otherwise the
// scanner's own steps where the directions show its lattice (angular_spacing.hpp MeasureSpacing:
// Δθ and Δφ measured apart, so a scanner of unequal steps keeps one point per cell), with the
// grid's edges half a step off the lattice's phase so that the samples sit at the cells' centres
// (a wrapping grid takes columns = round(2π/Δθ) and re-measures the phase at 2π/columns; an
// incoherent phase, R < 0.5, puts the first samples half a step inside instead). Where only one
// axis shows a lattice (a profile scanner's rows at a fixed zenith step, its sweeps at uneven
// azimuths) and that step is within a factor 4 of δ below, that axis keeps it (and its phase)
// and the other takes δ² / step, so the cells keep the density rule's area. Where there is
// no lattice, or it would make more than 4 cells per point of the density δ below, square cells
// of side
//   δ = sqrt(A / N),  A = occupied angular area, N = number of distinct points (the points less
//   the share the spacing sample sees repeated exactly: SpacingSample::RepeatedShare),
// so the occupied part of the grid holds about one cell per point. A is the area of the occupied
// bins at the finest bin size (0.2°·2^k, k ≤ 6) where the points average at least 4 per occupied
// bin — finer bins would measure the sampling rather than the surface — raised where needed so
// that the grid's whole box holds at most 4 cells per point (seen from a point that is no
// scanner, the points crowd into part of the box). The steps are then raised where needed so the
// grid stays within 2^31 cells and 65535 tiles of `tile_size` per axis. kInvalidArgument for an
// empty extent.
Result<AngularGrid> FitAngularGrid(const AngularExtent& extent, double step,
                                   std::uint32_t tile_size);

}  // namespace asbuilt
