// Internal to asbuilt_model_solids: the few Vec3 operations and checks its builders share (plain
// arithmetic on storage/feature.hpp's Vec3; no OCCT).
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "storage/feature.hpp"

namespace asbuilt::solid_vector {

inline Vec3 Add(const Vec3& a, const Vec3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
inline Vec3 Sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
inline Vec3 Scale(const Vec3& a, double s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}
inline double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
inline Vec3 Cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double Norm(const Vec3& a) {
  return std::sqrt(Dot(a, a));
}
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
