// MeshView: out-of-core traversal of a scan's mesh layer (the grid mesh of seed 000 §4.2).
//
// Owns: vertex and triangle handles, and the queries of the paper's out-of-core access —
// positions, incident triangles and neighbours of a vertex, the triangles a tile owns, boundary
// edges and connected components of a region — over mesh and point tiles loaded lazily through a
// TileCache with a byte budget. A vertex is (tile, id): point `id` of the tile's PointTile.
// Loading is minimal: a lattice vertex's incident triangles live in the tiles of the (up to four)
// quads around it, so a query on a vertex inside a tile touches that tile only, one on a tile's
// first row or column also the tile(s) up and to the left. An explicit (Delaunay) mesh stores a
// triangle in the tile of its smallest corner, which may be any of the vertex's 8 neighbour tiles:
// its incidence queries read those mesh tiles (point tiles only where positions are asked for).
// Counters say how many point and mesh tiles were decoded, and which tiles were touched at all.
// The view reads one LMDB snapshot for its whole life, so it sees one consistent archive; keep it
// short-lived where a writer in the same process may need to grow the map.
// Memory: the cache budget, plus up to 32 recently used decoded tiles held in front of it, plus
// what a region query returns (BoundaryEdges and
// ConnectedComponents hold the region's triangles: about 64 bytes each).
// Thread-safety: not thread-safe (one thread per view); views over one store may run in parallel.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <utility>
#include <vector>

#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/mesh_tile.hpp"
#include "storage/status.hpp"
#include "storage/tile_cache.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct VertexHandle {
  TileCoord tile;
  std::uint32_t id = 0;
  friend bool operator==(const VertexHandle&, const VertexHandle&) = default;
  // A total order (tile row, tile column, id) and a 64-bit key with the same order.
  std::uint64_t Key() const {
    return (std::uint64_t{tile.row} << 48) | (std::uint64_t{tile.col} << 32) | id;
  }
  friend bool operator<(const VertexHandle& a, const VertexHandle& b) { return a.Key() < b.Key(); }
};

// A triangle by the tile that owns it. Lattice: slot = 3 · cell index in the tile + which
// (0 first, 1 second, 2 the lone triangle stored at a TR cell); explicit: slot = triangle index.
struct TriangleHandle {
  TileCoord owner;
  std::uint32_t slot = 0;
  friend bool operator==(const TriangleHandle&, const TriangleHandle&) = default;
};

// Cells [column0, column1) × [row0, row1) of the grid (no wrap inside a rectangle).
struct CellRect {
  std::uint32_t column0 = 0, row0 = 0, column1 = 0, row1 = 0;
  bool Contains(CellCoord cell) const {
    return cell.column >= column0 && cell.column < column1 && cell.row >= row0 && cell.row < row1;
  }
};

struct MeshViewCounters {
  std::uint64_t point_tiles_loaded = 0;  // decoded from the store (cache misses)
  std::uint64_t mesh_tiles_loaded = 0;
  CacheCounters cache;
};

class MeshView {
 public:
  // A view of `scan`'s mesh layer `layer` (kNotFound when the scan has no such mesh layer).
  // REQUIRES: `store` outlives the view.
  static Result<std::unique_ptr<MeshView>> Open(const TileStore& store, const ScanInfo& scan,
                                                std::string_view layer = "mesh",
                                                std::uint64_t cache_bytes = 256ull << 20);
  ~MeshView();

  const ScanInfo& scan() const { return scan_; }
  const TileGrid& grid() const { return grid_; }
  double quantum() const { return quantum_; }  // the archive's coordinate step, metres

  // The vertex in `cell`, or nullopt for a no-return cell. REQUIRES: cell inside the grid.
  Result<std::optional<VertexHandle>> VertexAt(CellCoord cell);
  // kNotFound for a handle whose tile or id does not exist.
  Result<CellCoord> CellOf(VertexHandle vertex);
  Result<std::array<double, 3>> Position(VertexHandle vertex);  // scanner frame, metres
  Result<float> Intensity(VertexHandle vertex);                 // 0..1

  // Triangles stored in `tile` (none for a tile without points), appended to `out`.
  Status OwnedTriangles(TileCoord tile, std::vector<TriangleHandle>& out);
  // The corners of `triangle`, in its winding order. kCorruption when the mesh refers to a cell
  // without a point or an id past the tile's points.
  Result<std::array<VertexHandle, 3>> Corners(TriangleHandle triangle);
  // The same with the corners' grid cells.
  Status CornersWithCells(TriangleHandle triangle, std::array<VertexHandle, 3>& corners,
                          std::array<CellCoord, 3>& cells);
  // Triangles with `vertex` as a corner, appended to `out` (each once).
  Status IncidentTriangles(VertexHandle vertex, std::vector<TriangleHandle>& out);
  // Vertices sharing a triangle with `vertex`, sorted, each once; replaces `out`.
  Status Neighbours(VertexHandle vertex, std::vector<VertexHandle>& out);

  // The tiles that may own a triangle with all corners in `region`, in row-major order: the
  // region's tiles and, for a lattice, the tile column left of it (a lone triangle's owner).
  // kInvalidArgument for a region past the grid.
  Result<std::vector<TileCoord>> OwnerTiles(const CellRect& region) const;
  // The region's triangles: those whose three corners lie in `region`.
  Status TrianglesIn(const CellRect& region, std::vector<TriangleHandle>& out);
  // Edges of exactly one region triangle, oriented as in that triangle.
  Result<std::vector<std::pair<VertexHandle, VertexHandle>>> BoundaryEdges(const CellRect& region);
  // Vertex sets (each sorted) of the connected components of the region's triangles, largest
  // first.
  Result<std::vector<std::vector<VertexHandle>>> ConnectedComponents(const CellRect& region);

  MeshViewCounters counters() const;
  // Every tile whose points or mesh this view has decoded, sorted (row, column).
  std::vector<TileCoord> TouchedTiles() const;

 private:
  class Impl;
  MeshView(const ScanInfo& scan, const TileGrid& grid, double quantum, std::unique_ptr<Impl> impl);
  ScanInfo scan_;
  TileGrid grid_;
  double quantum_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace asbuilt
