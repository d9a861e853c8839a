#include "tools/cli/surface_file.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "algorithms/jobs/primitive_json.hpp"

namespace asbuilt::cli {
namespace {

// The primitive `id` of scan `scan_id` in a detection's JSON, or null.
const nlohmann::json* DetectedPrimitive(const nlohmann::json& j, std::uint32_t id,
                                        std::uint32_t scan_id) {
  if (!j.contains("scans") || !j["scans"].is_array()) return nullptr;
  for (const nlohmann::json& scan : j["scans"]) {
    if (!scan.contains("scan") || scan["scan"] != scan_id || !scan.contains("primitives")) continue;
    for (const nlohmann::json& p : scan["primitives"])
      if (p.contains("id") && p["id"] == id) return &p;
  }
  return nullptr;
}

Result<BaseSurface> SurfaceOf(const Primitive& p, const std::string& path) {
  BaseSurface surface;
  if (p.type == PrimitiveType::kPlane) {
    const double n = std::sqrt(p.normal[0] * p.normal[0] + p.normal[1] * p.normal[1] +
                               p.normal[2] * p.normal[2]);
    if (!(n > 0)) return Status::BadInput(path + ": the plane's normal is zero");
    surface.type = BaseSurface::Type::kPlane;
    surface.normal = {p.normal[0] / n, p.normal[1] / n, p.normal[2] / n};
    surface.d = p.offset / n;
    return surface;
  }
  if (p.type == PrimitiveType::kCylinder) {
    const double n = std::sqrt(p.axis_dir[0] * p.axis_dir[0] + p.axis_dir[1] * p.axis_dir[1] +
                               p.axis_dir[2] * p.axis_dir[2]);
    if (!(n > 0) || !(p.radius > 0))
      return Status::BadInput(path + ": the cylinder has a zero axis or radius");
    surface.type = BaseSurface::Type::kCylinder;
    surface.point = p.axis_point;
    surface.axis = {p.axis_dir[0] / n, p.axis_dir[1] / n, p.axis_dir[2] / n};
    surface.radius = p.radius;
    return surface;
  }
  return Status::BadInput(path + ": holds a " + std::string(PrimitiveTypeName(p.type)) +
                          "; pick intersects the ray with planes and cylinders");
}

}  // namespace

Result<BaseSurface> ReadSurfaceFile(const std::string& path, std::optional<std::uint32_t> primitive,
                                    std::uint32_t scan_id) {
  std::ifstream in(path);
  if (!in) return Status::NotFound(path + ": cannot open the surface file");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) return Status::BadInput(path + ": not JSON (fit --json or detect output)");
  const nlohmann::json* surface = &j;
  if (j.contains("scans")) {
    if (!primitive)
      return Status::BadInput(path +
                              ": a detection holds many surfaces; choose one with "
                              "--primitive ID");
    surface = DetectedPrimitive(j, *primitive, scan_id);
    if (!surface)
      return Status::BadInput(path + ": no primitive " + std::to_string(*primitive) + " of scan " +
                              std::to_string(scan_id));
  } else if (primitive) {
    return Status::BadInput(path + ": holds one fit, not a detection: --primitive does not apply");
  }
  Result<Primitive> parsed = PrimitiveFromJson(*surface);
  if (!parsed.ok()) return parsed.status().WithContext(path);
  return SurfaceOf(parsed.value(), path);
}

}  // namespace asbuilt::cli
