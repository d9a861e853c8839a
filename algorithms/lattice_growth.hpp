// Growth over the scan lattice for callers that work in lattice terms (seed 000 §4.3): automatic
// detection (algorithms/detect.hpp), which grows many regions over one lattice, and seeded fits
// of a given type over SurfaceTiles the caller holds.
//
// Owns: no rule of its own — the neighbourhood is algorithms/growth/lattice_neighbourhood.hpp
// (8-neighbourhood, the grid mesh's depth-break rule, stored normals, outliers left out) and the
// growth algorithms/growth/surface_grower.hpp (acceptance, warm-started refits on an even sample,
// the drift rule, the final fit) and seeded_growth.hpp. LatticeGrower bundles the two for
// detection; GrowSurfaceFromSeed is GrowFromSeed over the lattice with a given type, reported in
// lattice terms. Seeded fits that should pick their neighbourhood (and `auto`) call
// algorithms/region_growing.hpp FitSurfaceFromSeed.
// Memory: the PointMaps (8 bytes per point of each tile seen), a region 8 bytes per member plus
// its sample (56 bytes per sampled point, at most fit_sample).
// Thread-safety: one thread per grower (and per SurfaceTiles).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/growth/fit_sample.hpp"
#include "algorithms/growth/lattice_neighbourhood.hpp"
#include "algorithms/growth/point_maps.hpp"
#include "algorithms/growth/seeded_growth.hpp"
#include "algorithms/growth/surface_grower.hpp"
#include "algorithms/primitive_fit.hpp"
#include "algorithms/surface_tiles.hpp"

namespace asbuilt {

struct LatticeGrowOptions : GrowthRules, LatticeRules {};

// The lattice neighbourhood and the grower over it.
class LatticeGrower {
 public:
  // REQUIRES: `tiles` and `maps` outlive the grower; maps sized by the grid's tile count.
  LatticeGrower(SurfaceTiles& tiles, PointMaps& maps, const LatticeGrowOptions& options)
      : lattice_(tiles, maps, options), grower_(lattice_, options) {}

  // The decoded tile, its maps allocated.
  Result<std::shared_ptr<const SurfaceTile>> Tile(std::uint32_t index) {
    return lattice_.Tile(index);
  }
  // As SurfaceGrower::Start, Grow and Undo.
  GrowingRegion Start(PrimitiveType type, std::uint32_t label,
                      std::span<const SurfacePoint> members, std::span<const Vec3> points,
                      std::span<const Vec3> normals, const FitResult& seed_fit) {
    return grower_.Start(type, label, members, points, normals, seed_fit);
  }
  Status Grow(GrowingRegion& r, std::uint64_t limit) { return grower_.Grow(r, limit); }
  void Undo(GrowingRegion& r) { grower_.Undo(r); }

 private:
  LatticeNeighbourhood lattice_;
  SurfaceGrower grower_;
};

// The seeded growth (seed fit, final fit, the region's points in the order grown, refits, drift,
// tolerance) and the tiles it decoded.
struct LatticeFit : SeededGrowth {
  std::vector<std::uint32_t> tiles;  // every tile decoded, row-major indices
};

// Fits `type` to the points in `seed` cells (no-return cells and outliers skipped) and grows it
// over the lattice up to `max_points`; the final fit is on the region's sample. kInvalidArgument
// when the seed holds too few points or the fit fails; errors of the tiles otherwise.
Result<LatticeFit> GrowSurfaceFromSeed(SurfaceTiles& tiles, std::span<const CellCoord> seed,
                                       PrimitiveType type, const LatticeGrowOptions& options,
                                       std::uint64_t max_points = 20'000'000);

}  // namespace asbuilt
