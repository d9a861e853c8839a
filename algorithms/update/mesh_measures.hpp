// Measures of a triangle mesh (algorithms/model/solids/triangle_mesh.hpp: the one mesh type of
// the solids and of the solid update, seed 001 §4.1 "3D loading", §4.4) that the update checks
// besides those triangle_mesh.hpp owns (open edges, signed volume): its bounding box, area and
// mean edge length.
// Loading a mesh or STEP file is mesh_input.hpp.
// Thread-safety: pure functions.
#pragma once

#include <array>

#include "algorithms/model/solids/triangle_mesh.hpp"

namespace asbuilt {

struct MeshBox {
  std::array<double, 3> min{}, max{};  // both 0 for a mesh without vertices
};

// The box of the vertices.
MeshBox BoundingBox(const TriangleMesh& mesh);
// Σ of the triangles' areas, square metres.
double SurfaceArea(const TriangleMesh& mesh);
// The mean length of the mesh's edges (each undirected edge once), metres; 0 without triangles:
// the sector's resolution (seed 001 §4.4's re-meshing target, §4.5's β).
double MeanEdgeLength(const TriangleMesh& mesh);

}  // namespace asbuilt
