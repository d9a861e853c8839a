// Growing one base surface over the scan lattice (seed 000 §4.3): the growth step shared by
// automatic detection (algorithms/detect.hpp) and seeded fits (GrowSurfaceFromSeed below).
//
// Owns: the per-point label and visit maps, a region's uniform fit sample, and breadth-first
// growth over SurfaceTiles. A neighbour (one of the 8 lattice cells around a region point) joins
// when it is not an outlier, the edge to it is no longer than max_edge_factor × the cell spacing
// at the nearer range (the grid mesh's depth-break rule, algorithms/grid_mesh.hpp), it lies within
// the distance tolerance of the current surface and its normal (from the `normals` layer) within
// the angle tolerance of the surface's. The region refits whenever it has grown by half, from its
// current surface (a warm start), on an even subset (4000) of its uniform sample of at most
// fit_sample points, and once more at the end on the whole sample; a refit whose
// robust scale jumps by half against the last one (a pipe into its elbow) rolls back to the last
// good fit and stops the growth (`drifted`).
// Why not MeshView and one-ring normals (algorithms/region_growing.hpp): per-vertex incidence
// queries and one-ring PCA cost about 2.6 µs a vertex, and a one-ring normal of 8 neighbours at
// close range is mostly noise (a pipe at 1 m stops growing after a few thousand vertices); the
// lattice walk with stored normals is an order of magnitude faster and grows the whole pipe.
// Memory: the maps hold 8 bytes per point of each tile they have seen; a region 8 bytes per
// member plus its sample (48 bytes per sampled point, at most fit_sample).
// Thread-safety: one thread per grower (and per SurfaceTiles).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/primitive_fit.hpp"
#include "algorithms/surface_tiles.hpp"

namespace asbuilt {

// The label (a region's id, 0 for none) and visit stamp of every point, one array pair per tile,
// allocated when a tile is first seen. Stamp: the growth attempt that last looked at the point
// (low 30 bits) and two flags the caller may use (bits 30 and 31).
class PointMaps {
 public:
  static constexpr std::uint32_t kAttemptMask = (1u << 30) - 1;
  static constexpr std::uint32_t kFlagA = 1u << 30, kFlagB = 1u << 31;

  explicit PointMaps(std::uint32_t tiles) : label_(tiles), stamp_(tiles) {}
  void Ensure(const SurfaceTile& t);
  std::uint32_t& Label(SurfacePoint p) { return label_[p.tile][p.point]; }
  std::uint32_t& Stamp(SurfacePoint p) { return stamp_[p.tile][p.point]; }
  std::vector<std::vector<std::uint32_t>>& labels() { return label_; }

 private:
  std::vector<std::vector<std::uint32_t>> label_, stamp_;
};

// A uniform sample of a region in growth order: the members whose index is a multiple of the
// stride, the stride doubling whenever the sample is full.
struct FitSample {
  std::vector<Vec3> points, normals;
  std::vector<std::uint64_t> members;
  std::uint64_t stride = 1;
  std::size_t cap = 50000;

  void Add(std::uint64_t member, const Vec3& p, const Vec3& n);
  // Drops the entries of members from `size` on (the roll-back of a region).
  void Truncate(std::uint64_t size);
};

struct GrowingRegion {
  PrimitiveType type = PrimitiveType::kPlane;
  std::uint32_t label = 0;
  FitResult fit;  // the current surface: the seed's, then the last refit's
  double tolerance = 0, seed_scale = 0;
  std::vector<SurfacePoint> members;  // in the order grown
  FitSample sample;
  int refits = 0;
  bool drifted = false;
};

struct LatticeGrowOptions {
  double distance_tolerance = 0.004;  // metres, at least; 3 × the seed's robust scale when larger
  double angle_tolerance_degrees = 15;
  double max_edge_factor = 20;
  std::size_t fit_sample = 20'000;
};

class LatticeGrower {
 public:
  // REQUIRES: `tiles` and `maps` outlive the grower; maps sized by the grid's tile count.
  LatticeGrower(SurfaceTiles& tiles, PointMaps& maps, const LatticeGrowOptions& options);

  // The decoded tile, its maps allocated.
  Result<std::shared_ptr<const SurfaceTile>> Tile(std::uint32_t index);
  // A region of `type` labelled `label` from the seed points within the tolerance of `seed_fit`.
  // REQUIRES: members, points and normals of equal length, the members unlabelled.
  GrowingRegion Start(PrimitiveType type, std::uint32_t label,
                      std::span<const SurfacePoint> members, std::span<const Vec3> points,
                      std::span<const Vec3> normals, const FitResult& seed_fit);
  // Grows `r` breadth-first (its member list is the queue) until no neighbour joins or it holds
  // `limit` points, then fits it on its whole sample. Errors of the tiles.
  Status Grow(GrowingRegion& r, std::uint64_t limit);
  // Unlabels the region's points and empties it.
  void Undo(GrowingRegion& r);

 private:
  // Refits from the region's surface: `final` on the whole sample, else on at most
  // kTrackingSample points of it.
  Result<FitResult> Refit(const GrowingRegion& r, bool final) const;
  static constexpr std::size_t kTrackingSample = 4000;

  SurfaceTiles& tiles_;
  PointMaps& maps_;
  LatticeGrowOptions o_;
  double cos_angle_ = 1, spacing_ = 1e-3;
  std::uint32_t next_attempt_ = 1;
};

struct LatticeFit {
  FitResult seed_fit, fit;
  std::vector<SurfacePoint> points;  // the region, in the order grown
  int refits = 0;
  bool drifted = false;
  double distance_tolerance = 0;
  std::vector<std::uint32_t> tiles;  // every tile decoded, row-major indices
};

// Fits `type` to the points in `seed` cells (no-return cells and outliers skipped) and grows it
// over the lattice up to `max_points`; the final fit is on the region's sample. kInvalidArgument
// when the seed holds too few points or the fit fails; errors of the tiles otherwise.
Result<LatticeFit> GrowSurfaceFromSeed(SurfaceTiles& tiles, std::span<const CellCoord> seed,
                                       PrimitiveType type, const LatticeGrowOptions& options,
                                       std::uint64_t max_points = 20'000'000);

}  // namespace asbuilt
