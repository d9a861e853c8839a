// Closed meshes with analytic distance fields for the update tests: an axis-aligned box and a
// capped cylinder about z, wound counter-clockwise seen from outside.
#pragma once

#include <cmath>
#include <numbers>

#include "algorithms/model/solids/triangle_mesh.hpp"

namespace asbuilt::testing {

inline TriangleMesh BoxMesh(const std::array<double, 3>& lo, const std::array<double, 3>& hi) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back({i & 1 ? hi[0] : lo[0], i & 2 ? hi[1] : lo[1], i & 4 ? hi[2] : lo[2]});
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// Radius r, z in [0, h], n segments round, `rings` + 1 rings of vertices along z.
inline TriangleMesh CylinderMesh(double r, double h, std::uint32_t n, std::uint32_t rings = 1) {
  TriangleMesh m;
  for (std::uint32_t k = 0; k <= rings; ++k)
    for (std::uint32_t i = 0; i < n; ++i) {
      const double a = 2 * std::numbers::pi * i / n;
      m.vertices.push_back({r * std::cos(a), r * std::sin(a), h * k / rings});
    }
  const auto v = [n](std::uint32_t k, std::uint32_t i) { return k * n + i % n; };
  for (std::uint32_t k = 0; k < rings; ++k)
    for (std::uint32_t i = 0; i < n; ++i) {
      m.triangles.push_back({v(k, i), v(k, i + 1), v(k + 1, i + 1)});
      m.triangles.push_back({v(k, i), v(k + 1, i + 1), v(k + 1, i)});
    }
  const auto bottom = static_cast<std::uint32_t>(m.vertices.size());
  m.vertices.push_back({0, 0, 0});
  m.vertices.push_back({0, 0, h});
  for (std::uint32_t i = 0; i < n; ++i) {
    m.triangles.push_back({bottom, v(0, i + 1), v(0, i)});
    m.triangles.push_back({bottom + 1, v(rings, i), v(rings, i + 1)});
  }
  return m;
}

}  // namespace asbuilt::testing
