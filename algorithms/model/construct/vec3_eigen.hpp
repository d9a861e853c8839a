// Conversions between the feature model's plain Vec3 (storage/feature.hpp) and Eigen's vectors,
// for the .cpp files that do the geometry of features (the construction, automatic modelling,
// outlines, the tests' scorer). Eigen stays out of the public headers of the model.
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
