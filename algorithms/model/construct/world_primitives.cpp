#include "algorithms/model/construct/world_primitives.hpp"

#include <Eigen/Dense>

namespace asbuilt {
namespace {

using V = Eigen::Vector3d;
V E(const Vec3& v) {
  return {v[0], v[1], v[2]};
}
Vec3 A(const V& v) {
  return {v.x(), v.y(), v.z()};
}

}  // namespace

Primitive TransformPrimitive(const Primitive& surface, const std::array<double, 16>& pose) {
  Eigen::Matrix3d rotation;
  V translation;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c)
      rotation(r, c) = pose[4 * r + c];
    translation[r] = pose[4 * r + 3];
  }
  Primitive out = surface;
  const V normal = rotation * E(surface.normal);
  out.normal = A(normal);
  out.offset = surface.offset - normal.dot(translation);  // n'·(Rp + t) + d' = n·p + d
  out.axis_point = A(rotation * E(surface.axis_point) + translation);
  out.axis_dir = A(rotation * E(surface.axis_dir));
  out.center = A(rotation * E(surface.center) + translation);
  return out;
}

std::vector<ModelInputPrimitive> WorldPrimitives(const DetectResult& detection,
                                                 std::uint32_t scan_id,
                                                 const std::array<double, 16>& pose) {
  std::vector<ModelInputPrimitive> out;
  for (const DetectedPrimitive& p : detection.primitives)
    out.push_back({scan_id, p.id, TransformPrimitive(p.fit.primitive, pose), p.axial_min,
                   p.axial_max, p.points});
  return out;
}

}  // namespace asbuilt
