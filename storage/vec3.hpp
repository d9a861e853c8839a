// Vec3 (the std::array<double, 3> of storage/feature.hpp, rigid_transform.hpp, index/ and
// algorithms/) and the handful of arithmetic operations every layer needs on it, written once:
// before, a dozen .cpp files each carried their own Dot/Sub/Cross. Plain inline functions, no
// operators, so a caller says which operation it means and Eigen's operators never collide.
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <cmath>

namespace asbuilt {

using Vec3 = std::array<double, 3>;

namespace vec3 {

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

}  // namespace vec3
}  // namespace asbuilt
