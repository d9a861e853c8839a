// The neighbourhood a base surface grows over (seed 000 §4.3, Fig. 9: the system "fits a surface
// to vertices in the seed region and searches the adjacent vertices that lie on the surface"):
// what region growing needs of a scan, and nothing of how it is stored.
//
// Owns: the interface only. A point is a SurfacePoint (row-major tile index, index of the point
// in its tile's PointTile), the same for every neighbourhood, so a region reads alike whatever it
// grew over. A neighbourhood gives a point's position and unit normal, says which points are
// usable (not an outlier, with a normal), which are adjacent (and not across a depth break),
// which are already in a region (the label of each point), and which tiles it has decoded.
// Implemented over the scan lattice with the stored `normals` layer (lattice_neighbourhood.hpp)
// and over the grid mesh with one-ring normals (mesh_neighbourhood.hpp); the growth itself is
// surface_grower.hpp, one algorithm for both.
// Why the neighbours come out in batches (Expand) with their positions and normals: the grower
// asks once per region point, not once per neighbour, so the interface costs two virtual calls a
// point (its expansion, its label) on the hot path of automatic detection — within the noise of
// detection's rate (same-run A/B against the pre-interface binary).
// Thread-safety: an implementation serves one thread.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/primitive.hpp"
#include "algorithms/surface_tiles.hpp"
#include "index/tile_grid.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// A usable point with what growth tests of it.
struct GrowthPoint {
  SurfacePoint point;
  Vec3 position{};  // scanner frame, metres
  Vec3 normal{};    // unit, facing the scanner
};

// The usable points of a seed, in parallel arrays (the form FitPrimitive takes).
struct GrowthSeed {
  std::vector<SurfacePoint> members;
  std::vector<Vec3> points, normals;
};

class GrowthNeighbourhood {
 public:
  virtual ~GrowthNeighbourhood() = default;

  virtual const TileGrid& grid() const = 0;
  // Appends the usable points of `cells` to `seed`, in the cells' order, each once: no-return
  // cells, outliers, points without a normal and points already in a region are left out.
  // kInvalidArgument for a cell outside the grid; errors of the tiles otherwise.
  virtual Status SeedPoints(std::span<const CellCoord> cells, GrowthSeed& seed) = 0;
  // Starts a growth attempt: from here on no point has been looked at.
  virtual void BeginAttempt() = 0;
  // Appends to `out` the neighbours of region point `p` that are in no region, have not been
  // looked at in this attempt, and are usable and adjacent to `p` across no depth break; each
  // point considered is marked looked at (a rejected point is not tested again by a refitted
  // surface). Errors of the tiles.
  virtual Status Expand(SurfacePoint p, std::vector<GrowthPoint>& out) = 0;
  // The region a point belongs to (0: none).
  virtual std::uint32_t Label(SurfacePoint p) const = 0;
  virtual void SetLabel(SurfacePoint p, std::uint32_t label) = 0;
  // Every tile decoded so far, sorted (row, column).
  virtual std::vector<TileCoord> TouchedTiles() const = 0;
  // The grid cell of point `p` (for a GrowthObserver, growth_observer.hpp). Errors of the tiles.
  virtual Result<CellCoord> CellOf(SurfacePoint p) = 0;
};

}  // namespace asbuilt
