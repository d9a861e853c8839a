// Measures of a triangle mesh (algorithms/model/solids/triangle_mesh.hpp: the one mesh type of
// the solids and of the solid update, seed 001 §4.1 "3D loading", §4.4) that the update checks
// besides those triangle_mesh.hpp owns (open edges, signed volume): its bounding box and area.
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

}  // namespace asbuilt
