// Mesh of a binned (unstructured) scan: the 2D Delaunay triangulation of its points in the
// (azimuth, zenith) plane, per tile with its halo, stitched so neighbouring tiles agree.
//
// Owns: one tile's explicit mesh (storage/mesh_tile.hpp kExplicit). Binned points carry no
// scanner lattice (one point per cell at most, anywhere in its cell), so the mesh is the Delaunay
// triangulation of their directions in cell units u = (θ − θ0)/Δθ, v = (φ − φ0)/Δφ (seed 000
// §4.2: "point data can be mapped on a Mercator image ... converted to a mesh model using 2D
// Delaunay triangulation"). Each tile triangulates its points and those of its 8 neighbour tiles
// (CGAL, exact predicates), neighbours across the azimuth wrap shifted by a full turn, and keeps
// the triangles it owns (the tile of the corner with the smallest global cell index) whose
// circumcircle lies inside the area those 9 tiles cover. Such a circle holds no point of the
// whole scan, so every kept triangle belongs to the scan's global Delaunay triangulation: tiles
// agree at their borders, and no two kept triangles overlap (for points in general position; four
// exactly cocircular directions could be split differently by two tiles). Triangles with a larger
// circumcircle span gaps of about a tile and are left out. The TriangleFilter of grid_mesh.hpp
// then drops those across depth breaks, as for lattices.
// Thread-safety: a pure function of the context.
#pragma once

#include "algorithms/grid_mesh.hpp"
#include "engine/visit/tile_context.hpp"
#include "storage/mesh_tile.hpp"

namespace asbuilt {

// Fills `out` (header and vertex count preset) with the explicit mesh of the context's tile.
// REQUIRES: the context holds the visitor's one-tile halo.
Status TriangulateBinnedTile(const TileContext& context, const TriangleFilter& filter,
                             MeshTile& out);

}  // namespace asbuilt
