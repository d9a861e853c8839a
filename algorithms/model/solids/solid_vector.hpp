// Internal to asbuilt_model_solids: the few Vec3 operations and checks its builders share (plain
// arithmetic on storage/feature.hpp's Vec3; no OCCT).
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "storage/feature.hpp"
#include "storage/vec3.hpp"

namespace asbuilt::solid_vector {

// The arithmetic is storage/vec3.hpp's; the builders call it by these names.
using vec3::Add;
using vec3::Cross;
using vec3::Dot;
using vec3::Norm;
using vec3::Scale;
using vec3::Sub;
inline bool Finite(const Vec3& a) {
  return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]);
}

// A number as errors print it ("0.0254", "-1e-09", "nan").
std::string Text(double value);

// Twice the signed area of a 2D polygon (positive counter-clockwise).
double TwiceSignedArea(const std::vector<std::array<double, 2>>& polygon);

// Why the closed polygon cannot bound a face, or "" when it can: fewer than 3 vertices, a
// non-finite or repeated consecutive vertex, an edge doubling back on the previous one, two edges
// that cross or touch, no area.
std::string PolygonProblem(const std::vector<std::array<double, 2>>& polygon);

}  // namespace asbuilt::solid_vector
