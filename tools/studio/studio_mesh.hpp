// MeshCall: the studio's `GET /api/mesh?scan&rect=u0,v0,u1,v1[&layer][&max_triangles]` — one
// block of a scan's grid mesh (seed 000 §4.2) for the 3D view, which streams the mesh block by
// block (each a rectangle of the grid's tiles) as it streams the points. The answer is
// engine/mesh/mesh_export.hpp's CollectMesh over the cell rectangle in the world frame: the
// triangles whose three corners lie inside it, the mesh `asbuilt export-mesh --rect --frame world`
// writes.
//
// Owns: the route's parameters and its binary answer, little-endian: "ASMS", uint32 vertices V,
// uint32 triangles T, uint32 0, float64 origin x y z (the middle of the vertices' box), V ×
// float32 x y z relative to the origin, V × uint8 intensity 0..255, T × 3 uint32 vertex indices
// (the export's winding and order).
// Thread-safety: one call reads its own view of the mesh; any number at once.
#pragma once

#include <string>

#include "tools/studio/studio_api.hpp"

namespace asbuilt::studio {

// kInvalidArgument for a bad parameter or a rectangle outside the grid; kNotFound without the
// scan or its mesh layer; kInvalidArgument (answered 413 by the caller when `too_large`) when the
// block holds more than max_triangles or its answer would pass the per-call limit.
Result<ApiAnswer> MeshCall(const FederatedArchive& archive, const StudioApiOptions& options,
                           const ApiRequest& request, bool& too_large);

}  // namespace asbuilt::studio
