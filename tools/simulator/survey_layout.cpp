#include "tools/simulator/survey_layout.hpp"

#include <cmath>
#include <string>

namespace asbuilt::sim {

Result<std::vector<Station>> PlanSurvey(Scene& scene, int count, const ScannerSettings& settings,
                                        const SurveyOptions& options) {
  if (count < 3) return Status::InvalidArgument("a survey needs at least 3 stations");
  ASBUILT_ASSIGN_OR_RETURN(std::vector<Station> stations,
                           PlaceStationsAround(scene, count, settings, options.margin_m));
  for (Station& station : stations)
    station.name = scene.name + "-survey-" + station.name.substr(station.name.rfind('-') + 1);
  Vec2 centre = Vec2::Zero();
  for (const Station& station : stations)
    centre += station.position.head<2>() / count;
  const double r = options.target_radius_m;
  for (int g = 0; g < count; ++g) {
    const Vec2 a = stations[g].position.head<2>();
    const Vec2 b = stations[(g + 1) % count].position.head<2>();
    const Vec2 mid = 0.5 * (a + b), along = (b - a).normalized();
    const Vec2 out = (mid - centre).normalized();
    // Across the line between the neighbours, which look along it: one outside, one inside, one
    // near the line and shifted along it, so that none hides another from either station. The
    // offsets and heights change with the gap: no two gaps' triangles are congruent (sides
    // differ by ≥ 0.1 m, far beyond the matching's 1 cm), none is level.
    const Vec2 plan[3] = {mid - 0.5 * along + (2.0 + 0.15 * g) * out,
                          mid + 0.4 * along - (1.8 + 0.1 * g) * out,
                          mid + (1.2 + 0.1 * g) * along + 0.2 * out};
    const double height[3] = {1.3 + 0.05 * g, 2.1, 1.6 - 0.05 * g};
    for (int k = 0; k < 3; ++k) {
      const std::string tag = std::to_string(3 * g + k + 1);
      const Vec3 c(plan[k].x(), plan[k].y(), height[k]);
      SceneObject sphere;
      sphere.name = "survey sphere " + tag;
      sphere.role = "sphere target";
      sphere.albedo = 0.8;
      sphere.shape = SphereShape{c, r};
      SceneObject pole;
      pole.name = "survey pole " + tag;
      pole.role = "pole";
      pole.albedo = 0.3;
      CylinderShape stick;
      stick.start = Vec3(c.x(), c.y(), 0);
      stick.end = Vec3(c.x(), c.y(), c.z() - r);
      stick.radius = options.pole_radius_m;
      pole.shape = stick;
      for (SceneObject* object : {&sphere, &pole}) {
        ASBUILT_RETURN_IF_ERROR(PrepareShape(object->shape));
        scene.objects.push_back(std::move(*object));
      }
    }
  }
  return stations;
}

}  // namespace asbuilt::sim
