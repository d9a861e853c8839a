// Closed meshes for the update tests: a cube, a UV sphere and a torus, wound counter-clockwise seen
// from outside, with their exact (polyhedral) volumes known in closed form where simple.
#pragma once

#include <array>
#include <cmath>
#include <map>
#include <numbers>

#include "algorithms/model/solids/triangle_mesh.hpp"

namespace asbuilt::test {

// The axis-aligned cube [o, o + side]³: 8 vertices, 12 triangles.
inline TriangleMesh CubeMesh(double side = 1, Vec3 o = {0, 0, 0}) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back(
        {o[0] + side * (i & 1), o[1] + side * ((i >> 1) & 1), o[2] + side * ((i >> 2) & 1)});
  // Vertex i has x = bit 0, y = bit 1, z = bit 2.
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

// A UV sphere of `radius` about `c`: poles and `rings` − 1 parallels of `segments` vertices.
inline TriangleMesh SphereMesh(double radius, int rings, int segments, Vec3 c = {0, 0, 0}) {
  TriangleMesh m;
  m.vertices.push_back({c[0], c[1], c[2] + radius});
  for (int i = 1; i < rings; ++i) {
    const double theta = std::numbers::pi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double phi = 2 * std::numbers::pi * j / segments;
      m.vertices.push_back({c[0] + radius * std::sin(theta) * std::cos(phi),
                            c[1] + radius * std::sin(theta) * std::sin(phi),
                            c[2] + radius * std::cos(theta)});
    }
  }
  m.vertices.push_back({c[0], c[1], c[2] - radius});
  const auto at = [segments](int ring, int j) {  // ring 1..rings-1
    return static_cast<std::uint32_t>(1 + (ring - 1) * segments + (j % segments));
  };
  const auto south = static_cast<std::uint32_t>(m.vertices.size() - 1);
  for (int j = 0; j < segments; ++j) {
    m.triangles.push_back({0, at(1, j), at(1, j + 1)});
    for (int i = 1; i + 1 < rings; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
    m.triangles.push_back({at(rings - 1, j), south, at(rings - 1, j + 1)});
  }
  return m;
}

// A torus about z: tube radius r at distance R, `u` × `v` quads split in two.
inline TriangleMesh TorusMesh(double R, double r, int u, int v) {
  TriangleMesh m;
  for (int i = 0; i < u; ++i)
    for (int j = 0; j < v; ++j) {
      const double a = 2 * std::numbers::pi * i / u, b = 2 * std::numbers::pi * j / v;
      m.vertices.push_back({(R + r * std::cos(b)) * std::cos(a),
                            (R + r * std::cos(b)) * std::sin(a), r * std::sin(b)});
    }
  const auto at = [u, v](int i, int j) {
    return static_cast<std::uint32_t>((i % u) * v + (j % v));
  };
  for (int i = 0; i < u; ++i)
    for (int j = 0; j < v; ++j) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

// The box [0, side]³ with each face an n × n grid of quads split in two (12 n² triangles, vertices
// shared across faces), the top face (z = side) dented by `depth` in a cosine bump of radius side/4
// about its centre: five flat faces and a flat top around a curved patch, what a model with a
// damaged patch looks like.
inline TriangleMesh DentedBoxMesh(int n, double side = 1, double depth = 0.1) {
  TriangleMesh m;
  std::map<std::array<int, 3>, std::uint32_t> index;
  const auto vertex = [&](std::array<int, 3> g) {
    const auto [it, added] = index.emplace(g, static_cast<std::uint32_t>(m.vertices.size()));
    if (added) {
      Vec3 p{side * g[0] / n, side * g[1] / n, side * g[2] / n};
      const double r = std::hypot(p[0] - side / 2, p[1] - side / 2);
      if (g[2] == n && r < side / 4)
        p[2] -= depth * 0.5 * (1 + std::cos(std::numbers::pi * r / (side / 4)));
      m.vertices.push_back(p);
    }
    return it->second;
  };
  // Face axis a at level 0 or n; (u, v) the other two axes, ordered so u × v points out.
  for (int a = 0; a < 3; ++a)
    for (int level : {0, n}) {
      int u = (a + 1) % 3, v = (a + 2) % 3;
      if (level == 0) std::swap(u, v);
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          const auto at = [&](int di, int dj) {
            std::array<int, 3> g{};
            g[a] = level;
            g[u] = i + di;
            g[v] = j + dj;
            return vertex(g);
          };
          m.triangles.push_back({at(0, 0), at(1, 0), at(1, 1)});
          m.triangles.push_back({at(0, 0), at(1, 1), at(0, 1)});
        }
    }
  return m;
}

}  // namespace asbuilt::test
