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

namespace {

Status Missing(const char* field) {
  return Status::BadInput(std::string("the surface has no numeric '") + field + "'");
}

Result<double> Number(const nlohmann::json& j, const char* field) {
  if (!j.contains(field) || !j[field].is_number()) return Missing(field);
  return j[field].get<double>();
}

Result<Vec3> Triple(const nlohmann::json& j, const char* field) {
  if (!j.contains(field) || !j[field].is_array() || j[field].size() != 3) return Missing(field);
  Vec3 v{};
  for (std::size_t k = 0; k < 3; ++k) {
    if (!j[field][k].is_number()) return Missing(field);
    v[k] = j[field][k].get<double>();
  }
  return v;
}

}  // namespace

Result<Primitive> PrimitiveFromJson(const nlohmann::json& j) {
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string())
    return Status::BadInput("the surface has no 'type' (plane, cylinder, cone, sphere, torus)");
  Primitive p;
  ASBUILT_ASSIGN_OR_RETURN(p.type, ParsePrimitiveType(j["type"].get<std::string>()));
  if (p.type == PrimitiveType::kPlane) {
    ASBUILT_ASSIGN_OR_RETURN(p.normal, Triple(j, "normal"));
    ASBUILT_ASSIGN_OR_RETURN(p.offset, Number(j, "offset"));
  } else if (p.type == PrimitiveType::kCylinder || p.type == PrimitiveType::kCone) {
    ASBUILT_ASSIGN_OR_RETURN(p.axis_point, Triple(j, "axis_point"));
    ASBUILT_ASSIGN_OR_RETURN(p.axis_dir, Triple(j, "axis_dir"));
    ASBUILT_ASSIGN_OR_RETURN(p.radius, Number(j, "radius"));
    if (p.type == PrimitiveType::kCone) {
      ASBUILT_ASSIGN_OR_RETURN(const double half_angle, Number(j, "half_angle_deg"));
      p.half_angle = half_angle * kDegree;
    }
  } else if (p.type == PrimitiveType::kSphere) {
    ASBUILT_ASSIGN_OR_RETURN(p.center, Triple(j, "center"));
    ASBUILT_ASSIGN_OR_RETURN(p.radius, Number(j, "radius"));
  } else {
    ASBUILT_ASSIGN_OR_RETURN(p.center, Triple(j, "center"));
    ASBUILT_ASSIGN_OR_RETURN(p.axis_dir, Triple(j, "axis_dir"));
    ASBUILT_ASSIGN_OR_RETURN(p.major_radius, Number(j, "major_radius"));
    ASBUILT_ASSIGN_OR_RETURN(p.minor_radius, Number(j, "minor_radius"));
  }
  return p;
}

}  // namespace asbuilt
