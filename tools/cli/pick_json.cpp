#include "tools/cli/pick_json.hpp"

#include <nlohmann/json.hpp>
#include <numbers>

namespace asbuilt::cli {
namespace {

constexpr double kRadian = std::numbers::pi / 180;

nlohmann::json Triple(const Vec3& v) {
  return nlohmann::json::array({v[0], v[1], v[2]});
}

}  // namespace

std::string PickJson(const PickResult& pick, const std::optional<BaseSurface>& surface) {
  nlohmann::json out;
  if (pick.point) {
    out["scanner"] = Triple(pick.point->position);
    out["world"] = Triple(pick.world);
    out["range"] = pick.point->range;
    out["intensity"] = pick.point->intensity;
    out["cell"] = {pick.point->cell.column, pick.point->cell.row};
  } else {
    out["scanner"] = out["world"] = out["range"] = out["intensity"] = out["cell"] = nullptr;
  }
  out["ray"] = Triple(pick.ray);
  out["azimuth"] = pick.angles.azimuth / kRadian;
  out["zenith"] = pick.angles.zenith / kRadian;
  if (surface) {
    if (pick.surface_distance)
      out["surface"] = {{"type", surface->type == BaseSurface::Type::kPlane ? "plane" : "cylinder"},
                        {"scanner", Triple(pick.surface_scanner)},
                        {"world", Triple(pick.surface_world)},
                        {"distance", *pick.surface_distance}};
    else
      out["surface"] = nullptr;  // the ray misses the surface
  }
  return out.dump();
}

}  // namespace asbuilt::cli
