// Conversions between the plain Vec3 of the public headers (std::array<double, 3>) and Eigen's
// vectors, for the .cpp files that do geometry with Eigen (the feature model's construction,
// automatic modelling and outlines, registration, the tests' scorer). Eigen stays out of the
// public headers.
// Thread-safety: pure functions.
#pragma once

#include <Eigen/Core>

#include "storage/feature.hpp"

namespace asbuilt::model_geometry {

using V = Eigen::Vector3d;
inline V E(const Vec3& v) {
  return {v[0], v[1], v[2]};
}
inline Vec3 A(const V& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace asbuilt::model_geometry
