#include "algorithms/jobs/primitive_json.hpp"

#include <numbers>

namespace asbuilt {
namespace {
constexpr double kDegree = std::numbers::pi / 180;
}  // namespace

nlohmann::json Vec3Json(const Vec3& v) {
  return nlohmann::json::array({v[0], v[1], v[2]});
}

nlohmann::json FitJson(const FitResult& fit) {
  const Primitive& p = fit.primitive;
  nlohmann::json j{{"type", PrimitiveTypeName(p.type)},
                   {"rms", fit.rms},
                   {"inliers", fit.inliers},
                   {"scale", fit.scale},
                   {"iterations", fit.iterations}};
  switch (p.type) {
    case PrimitiveType::kPlane:
      j["normal"] = Vec3Json(p.normal);
      j["offset"] = p.offset;
      break;
    case PrimitiveType::kCylinder:
      j["axis_point"] = Vec3Json(p.axis_point);
      j["axis_dir"] = Vec3Json(p.axis_dir);
      j["radius"] = p.radius;
      break;
    case PrimitiveType::kCone:
      j["axis_point"] = Vec3Json(p.axis_point);
      j["axis_dir"] = Vec3Json(p.axis_dir);
      j["radius"] = p.radius;
      j["half_angle_deg"] = p.half_angle / kDegree;
      break;
    case PrimitiveType::kSphere:
      j["center"] = Vec3Json(p.center);
      j["radius"] = p.radius;
      break;
    case PrimitiveType::kTorus:
      j["center"] = Vec3Json(p.center);
      j["axis_dir"] = Vec3Json(p.axis_dir);
      j["major_radius"] = p.major_radius;
      j["minor_radius"] = p.minor_radius;
      break;
  }
  const FitUncertainty& u = fit.uncertainty;
  j["uncertainty"] = {{"position", u.position},
                      {"direction_deg", u.direction / kDegree},
                      {"radius", u.radius},
                      {"minor_radius", u.minor_radius},
                      {"half_angle_deg", u.half_angle / kDegree}};
  return j;
}

}  // namespace asbuilt
