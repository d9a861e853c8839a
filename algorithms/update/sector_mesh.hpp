// The sector mesh M_K* of seed 001 §4.4–4.5: one or several scans' archive `mesh` layers as one
// TriangleMesh in the world frame (each scan's pose applied), with per vertex where it came from
// (scan, tile point, grid cell), its unit normal and its distance K from the scan's `distance`
// layer (algorithms/update/distance_layer.hpp) — the four-level mesh the discrete contour runs on.
//
// Owns: assembling the sector. The mesh layer is read through MeshView and CollectMesh
// (engine/mesh/mesh_export.hpp: exactly shared vertices, the same selection as `export-mesh`;
// a box visits only the tiles that can hold a point inside it), K through the ScanReader, one
// point tile at a time. Scans are not stitched to each other: each
// scan's mesh is its own component(s). Normals are the mesh's own (angle-weighted face normals,
// consistent with the triangles' winding, which the contour's local frame needs), not the
// `normals` layer's (oriented to the scanner, not to the winding).
// Memory: the sector itself — about 100 bytes a vertex and 12 a triangle (at most
// `max_triangles`, refused beyond) — plus the MeshView cache (`cache_bytes`).
// Thread-safety: reads the store through its own snapshots; the result is a value.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "engine/mesh/mesh_view.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct SectorMeshOptions {
  std::optional<CellRect> rect;              // grid cells of each scan (all three corners inside)
  std::optional<std::array<double, 6>> box;  // world xmin ymin zmin xmax ymax zmax (all corners)
  std::uint64_t max_triangles = 20'000'000;
  std::uint64_t cache_bytes = 256ull << 20;
};

struct SectorMesh {
  TriangleMesh mesh;                  // world frame, metres
  std::vector<std::uint32_t> scan;    // per vertex: the scan id it came from
  std::vector<VertexHandle> handle;   // per vertex: its (tile, point) in that scan
  std::vector<CellCoord> cell;        // per vertex: its grid cell in that scan
  std::vector<Vec3> normal;           // per vertex: unit, on the side the winding says
  std::vector<double> k;              // per vertex: K (seed 001 eq 4.11), metres
  std::uint64_t mesh_tiles_read = 0;  // mesh tiles decoded (a box reads only the tiles near it)
  std::size_t size() const { return mesh.vertices.size(); }
};

// The vertices' unit normals from the faces around them, each face weighted by its angle at the
// vertex (zero for a vertex in no non-degenerate triangle).
std::vector<Vec3> VertexNormals(const TriangleMesh& mesh);

// The sector of `scans`. kNotFound naming the scan when it has no `mesh` or `distance` layer;
// kBadInput when the distance layer was not written to the end or a mesh vertex has no K (the
// layer is older than the mesh); kInvalidArgument when the selection holds no triangle or more
// than `max_triangles`.
Result<SectorMesh> ReadSectorMesh(const TileStore& store, const std::vector<ScanInfo>& scans,
                                  const SectorMeshOptions& options);

}  // namespace asbuilt
