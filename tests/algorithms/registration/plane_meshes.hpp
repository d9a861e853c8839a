// Meshes of planes for the registration tests: flat grids and a closed box with shared vertices,
// wound counter-clockwise seen from outside. Thread-safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "storage/rigid_transform.hpp"

namespace asbuilt::testing {

struct PlaneMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

// A grid of nu × nv cells, origin + i·u/nu + j·v/nv, its triangles facing u × v, appended to
// `mesh` (its vertices its own).
void AddGrid(PlaneMesh& mesh, const Vec3& origin, const Vec3& u, const Vec3& v, int nu, int nv);

// The closed box [0, sx] × [0, sy] × [0, sz] meshed at `step` (which divides the sizes), vertices
// shared across its edges.
PlaneMesh BoxMesh(double sx, double sy, double sz, double step);

}  // namespace asbuilt::testing
