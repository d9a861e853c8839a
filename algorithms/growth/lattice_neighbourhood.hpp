// LatticeNeighbourhood: region growing's neighbourhood over the scan lattice (seed 000 §4.3),
// with the normals stored by `asbuilt normals` (algorithms/normals.hpp, seed 001 eq. 4.2) — the
// neighbourhood of automatic detection and, wherever a scan has its `normals` layer, of seeded
// fits (algorithms/region_growing.hpp).
//
// Owns: the lattice rules of adjacency and usability. A point's neighbours are the 8 cells
// around its cell (azimuth wrap included, SurfaceTiles::LatticeNeighbour); one is adjacent when
// the edge to it is no longer than max_edge_factor × the cell spacing at the nearer range (1.5 ×
// that on a diagonal) — the grid mesh's depth-break rule (algorithms/grid_mesh.hpp), so nothing
// the mesh would join is lost; usable when ingest did not flag it an outlier and its stored
// normal is set. Labels and looked-at stamps live in a PointMaps the caller owns (detection
// keeps flags of its own there).
// Why the lattice and not the mesh: on a lattice the mesh's adjacency is the 8-neighbourhood less
// the depth breaks, so the walk needs no per-vertex incidence queries, and the stored PCA normal
// of a 5 × 5 window replaces the one-ring normal, which at close range is mostly noise. Those two
// were the measured cost and weakness of mesh growth: from the same seed on the 0.6 m pipe of
// bench/detect_pipe.json (0.8 m away) the lattice takes its 1.01 M points in about 0.2 s, the mesh
// 828 k of them in 3.2 s at 20° and stops after 1.9 k at 15°.
// Memory: the PointMaps (8 bytes per point of each tile seen) and the tiles' cache.
// Thread-safety: one thread (with its SurfaceTiles and PointMaps).
#pragma once

#include <memory>

#include "algorithms/growth/neighbourhood.hpp"
#include "algorithms/growth/point_maps.hpp"
#include "algorithms/surface_tiles.hpp"

namespace asbuilt {

struct LatticeRules {
  double max_edge_factor = 20;  // the grid mesh's default (algorithms/grid_mesh.hpp)
  // Growth stays in tile columns [first_col, end_col) (a strip of detection with its halo,
  // algorithms/detect_strip.hpp); the default, every column, wraps in azimuth where the grid does.
  // With wrap_cols (the grid's tile columns, nonzero), the range is taken modulo wrap_cols, so it
  // may run on past the azimuth seam (end_col > wrap_cols); REQUIRES then first_col < wrap_cols
  // and end_col − first_col ≤ wrap_cols.
  std::uint32_t first_col = 0, end_col = UINT32_MAX, wrap_cols = 0;
  bool AllowsColumn(std::uint32_t col) const {
    if (wrap_cols == 0) return col >= first_col && col < end_col;
    return (col + wrap_cols - first_col) % wrap_cols < end_col - first_col;
  }
  bool Allows(const SurfaceTile& t) const { return AllowsColumn(t.coord.col); }
};

class LatticeNeighbourhood final : public GrowthNeighbourhood {
 public:
  // REQUIRES: `tiles` and `maps` outlive the object; maps sized by the grid's tile count.
  LatticeNeighbourhood(SurfaceTiles& tiles, PointMaps& maps, const LatticeRules& rules);

  // The decoded tile (nullptr for a tile without points), its maps allocated.
  Result<std::shared_ptr<const SurfaceTile>> Tile(std::uint32_t index);

  const TileGrid& grid() const override { return tiles_.grid(); }
  Status SeedPoints(std::span<const CellCoord> cells, GrowthSeed& seed) override;
  void BeginAttempt() override;
  Status Expand(SurfacePoint p, std::vector<GrowthPoint>& out) override;
  std::uint32_t Label(SurfacePoint p) const override { return maps_.Label(p); }
  void SetLabel(SurfacePoint p, std::uint32_t label) override { maps_.Label(p) = label; }
  std::vector<TileCoord> TouchedTiles() const override;
  Result<CellCoord> CellOf(SurfacePoint p) override;

 private:
  SurfaceTiles& tiles_;
  PointMaps& maps_;
  LatticeRules rules_;
  double spacing_ = 1e-3;  // radians between cells
  std::uint32_t next_attempt_ = 1, attempt_ = 0;
  std::shared_ptr<const SurfaceTile> tile_;  // the tile of the last point expanded
};

}  // namespace asbuilt
