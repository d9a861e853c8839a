// SurfaceTiles: a scan's points with their normals and planarity confidence, decoded tile by tile
// into flat arrays, for algorithms that walk the scan lattice point by point (automatic
// detection, algorithms/detect.hpp).
//
// Owns: the decoded form (positions in metres, normal and k_p from the `normals` layer of
// algorithms/normals.hpp, the ingest flags, the cell → point index), the lattice neighbours of a
// point (the 8 cells around its cell, azimuth wrap included). Tiles are read through a
// ScanReader (engine/tiles/scan_reader.hpp: one snapshot, a byte-budgeted cache of decoded tiles
// and a recent front), in a form of their own. Why not MeshView: on a lattice the mesh's adjacency
// is the 8-neighbourhood less the triangles across depth breaks, so a walker that repeats the
// mesh's break test on the edge (LatticeNeighbour's caller) needs no per-vertex incidence queries;
// and reading the stored normals replaces the per-vertex one-ring PCA. Those two were the measured
// cost of MeshView-based growth (about 380 k vertices/s).
// Memory: the cache budget (about 48 bytes per cached point) plus the reader's recent front (16
// tiles) and a few tiles pinned by callers. The archive's mapped pages it reads leave the
// process's resident set every 256 k points decoded (TileStore::ReleaseMappedPages), so a walk over
// a large scan does not hold the scan's file pages in its RSS.
// Thread-safety: one thread per SurfaceTiles; several over one store may run in parallel. Keep
// the object short-lived where this process writes to the store afterwards (its snapshot holds
// back a map growth).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "algorithms/primitive.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/status.hpp"
#include "storage/tile_cache.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// One tile's points, decoded.
struct SurfaceTile final : public CachedTile {
  TileCoord coord;
  std::uint32_t index = 0;  // row-major tile index in the grid
  std::uint32_t width = 0, height = 0;
  std::vector<std::int32_t> point_at;         // cell index in the tile → point index, or −1
  std::vector<std::uint32_t> cells;           // point → cell index in the tile
  std::vector<Vec3> positions;                // scanner frame, metres
  std::vector<std::array<float, 3>> normals;  // unit, facing the scanner; zero when unknown
  std::vector<float> confidence;              // k_p, 0 where unknown
  std::vector<std::uint8_t> flags;            // ingest flags (kFlagOutlier, ...)

  std::size_t size() const { return cells.size(); }
  std::size_t MemoryBytes() const override;
};

// A point of the scan: (row-major tile index, point index in the tile).
struct SurfacePoint {
  std::uint32_t tile = 0, point = 0;
  friend bool operator==(const SurfacePoint&, const SurfacePoint&) = default;
};

class SurfaceTiles {
 public:
  // kNotFound when the archive has no value layer `normals_layer` (run `asbuilt normals`), or a
  // tile with points lacks its normals tile. REQUIRES: `store` outlives the object.
  static Result<std::unique_ptr<SurfaceTiles>> Open(const TileStore& store, const ScanInfo& scan,
                                                    std::uint64_t cache_bytes,
                                                    const std::string& normals_layer = "normals");
  ~SurfaceTiles();

  const TileGrid& grid() const { return grid_; }
  const ScanInfo& scan() const { return scan_; }

  // The decoded tile (nullptr for a tile without points). kCorruption for a tile that does not
  // decode or whose normals tile does not match its points.
  Result<std::shared_ptr<const SurfaceTile>> Tile(std::uint32_t tile_index);
  // The point in the cell (dc, dr) cells from point `p` of `tile` (|dc|, |dr| ≤ the tile size);
  // nullopt for a no-return cell or outside the grid. `out` receives the tile holding it when that
  // is another tile, and is reset when it is `tile` itself.
  Result<std::optional<SurfacePoint>> LatticeNeighbour(const SurfaceTile& tile, std::uint32_t p,
                                                       int dc, int dr,
                                                       std::shared_ptr<const SurfaceTile>& out);

  std::uint64_t tiles_decoded() const;
  // Every tile decoded at least once, as row-major indices, sorted.
  std::vector<std::uint32_t> TouchedTiles() const;

 private:
  class Impl;
  SurfaceTiles(const ScanInfo& scan, const TileGrid& grid, std::unique_ptr<Impl> impl);
  ScanInfo scan_;
  TileGrid grid_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace asbuilt
