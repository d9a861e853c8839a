// Open patches for the closing tests (seed 001 §4.6): a spherical dent or bump over a disc in the
// plane z = 0 and a wavy height field over a square, wound counter-clockwise seen from above (from
// the air, as the sector's mesh faces its scanner), with the cap's volume in closed form.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <numbers>

#include "algorithms/model/solids/triangle_mesh.hpp"

namespace asbuilt::testing {

// The sphere through the disc of radius a in z = 0 and the point at depth h below its centre:
// its radius (a² + h²) / 2h.
inline double CapSphereRadius(double a, double h) {
  return (a * a + h * h) / (2 * h);
}

// π h² (3r − h) / 3: the volume between the cap and its base plane.
inline double CapVolume(double a, double h) {
  return std::numbers::pi * h * h * (3 * CapSphereRadius(a, h) - h) / 3;
}

// The cap over the disc of radius a, depth h: a dent (z ≤ 0, `dent`) or a bump (z ≥ 0); a centre
// vertex and `rings` rings of `segments` vertices on the sphere, the outermost on z = 0; the
// triangle count is segments · (2 rings − 1).
inline TriangleMesh CapPatch(double a, double h, int rings, int segments, bool dent = true) {
  const double r = CapSphereRadius(a, h), sign = dent ? 1 : -1;
  const auto height = [&](double rho) {
    return sign * ((r - h) - std::sqrt(std::max(0.0, r * r - rho * rho)));
  };
  TriangleMesh m;
  m.vertices.push_back({0, 0, height(0)});
  for (int k = 1; k <= rings; ++k)
    for (int j = 0; j < segments; ++j) {
      const double rho = a * k / rings, phi = 2 * std::numbers::pi * j / segments;
      m.vertices.push_back(
          {rho * std::cos(phi), rho * std::sin(phi), k == rings ? 0.0 : height(rho)});
    }
  const auto at = [segments](int k, int j) {
    return static_cast<std::uint32_t>(1 + (k - 1) * segments + (j % segments));
  };
  for (int j = 0; j < segments; ++j) {
    m.triangles.push_back({0, at(1, j), at(1, j + 1)});
    for (int k = 1; k < rings; ++k) {
      m.triangles.push_back({at(k, j), at(k + 1, j), at(k + 1, j + 1)});
      m.triangles.push_back({at(k, j), at(k + 1, j + 1), at(k, j + 1)});
    }
  }
  return m;
}

// z = f(x, y) over [0, side]², n × n quads split in two.
inline TriangleMesh HeightFieldPatch(double side, int n,
                                     const std::function<double(double, double)>& f) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = side * i / n, y = side * j / n;
      m.vertices.push_back({x, y, f(x, y)});
    }
  const auto at = [n](int i, int j) { return static_cast<std::uint32_t>(j * (n + 1) + i); };
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

}  // namespace asbuilt::testing
