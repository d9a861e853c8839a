// Tests of the scenes' surfaces as one mesh (tools/simulator/scene_mesh.hpp, `simulate
// --model-out` of the hall and the pipe rack): closed shapes enclose their analytic volume with
// faces turned outwards, rays from a station meet the mesh where the ray caster meets the scene
// (within the chord error), the survey layout's targets (survey_layout.hpp), and shapes without
// a bounded mesh named.
#include "tools/simulator/scene_mesh.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <string>

#include "tools/simulator/builtin_scenes.hpp"
#include "tools/simulator/bvh.hpp"
#include "tools/simulator/survey_layout.hpp"

namespace asbuilt::sim {
namespace {

// Σ (a · (b × c)) / 6 over the triangles: the enclosed volume, positive for outward faces.
double SignedVolume(const ClosedMesh& mesh) {
  double volume = 0;
  for (const auto& t : mesh.triangles)
    volume += mesh.vertices[t[0]].dot(mesh.vertices[t[1]].cross(mesh.vertices[t[2]])) / 6;
  return volume;
}

ClosedMesh MeshOf(Shape shape) {
  Scene scene;
  scene.name = "one";
  SceneObject object;
  object.name = "it";
  EXPECT_TRUE(PrepareShape(shape).ok());
  object.shape = std::move(shape);
  scene.objects.push_back(std::move(object));
  auto mesh = MeshSceneSurfaces(scene);
  EXPECT_TRUE(mesh.ok()) << mesh.status().ToString();
  return mesh.ok() ? *mesh : ClosedMesh{};
}

TEST(SceneMesh, ClosedShapesEncloseTheirVolumeFacingOutwards) {
  BoxShape box;
  box.center = Vec3(1, 2, 3);
  box.size = Vec3(2, 3, 4);
  box.rotation = AxisAngleRotation(Vec3(1, 2, 3), 0.7);
  EXPECT_NEAR(SignedVolume(MeshOf(box)), 24.0, 1e-9);
  SphereShape sphere{Vec3(-1, 0, 2), 0.5};
  const double ball = 4.0 / 3.0 * kPi * 0.125;
  // Facets at most 1 mm inside a 0.5 m sphere (0.5 mm along each of its curvatures): the
  // volume within 3 × 0.2 %.
  EXPECT_NEAR(SignedVolume(MeshOf(sphere)), ball, 6e-3 * ball);
  EXPECT_LT(SignedVolume(MeshOf(sphere)), ball);
  CylinderShape tank;
  tank.start = Vec3(0, 0, 0);
  tank.end = Vec3(1, 1, 3);
  tank.radius = 1.0;
  tank.caps = true;
  const double drum = kPi * std::sqrt(11.0);
  EXPECT_NEAR(SignedVolume(MeshOf(tank)), drum, 2e-3 * drum);
  ConeShape cone;
  cone.start = Vec3(0, 0, 0);
  cone.end = Vec3(0, 2, 0);
  cone.start_radius = 0.5;
  cone.end_radius = 0.2;
  cone.caps = true;
  const double frustum = kPi * 2 / 3 * (0.25 + 0.1 + 0.04);
  EXPECT_NEAR(SignedVolume(MeshOf(cone)), frustum, 3e-3 * frustum);
  TorusShape ring;
  ring.center = Vec3(0, 0, 1);
  ring.axis = Vec3(0, 1, 0);
  ring.major_radius = 2.0;
  ring.minor_radius = 0.3;
  ring.sweep = 2 * kPi;
  const double donut = 2 * kPi * kPi * 2.0 * 0.09;
  EXPECT_NEAR(SignedVolume(MeshOf(ring)), donut, 6e-3 * donut);
}

// Möller–Trumbore over every triangle: the nearest hit, or infinity.
double NearestHit(const ClosedMesh& mesh, const Ray& ray) {
  double best = kInfinity;
  for (const auto& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[t[0]], e1 = mesh.vertices[t[1]] - a, e2 = mesh.vertices[t[2]] - a;
    const Vec3 p = ray.direction.cross(e2);
    const double det = e1.dot(p);
    if (std::abs(det) < 1e-14) continue;
    const Vec3 s = ray.origin - a, q = s.cross(e1);
    const double u = s.dot(p) / det, v = ray.direction.dot(q) / det, hit = e2.dot(q) / det;
    if (u >= 0 && v >= 0 && u + v <= 1 && hit > 0) best = std::min(best, hit);
  }
  return best;
}

// The mesh is the scene: rays from the stations meet both at one range, within the chord error
// and the facet's slant (a ray grazing a curved surface sees the chord further off).
void ExpectMeshIsTheScene(const std::string& name, std::size_t min_triangles) {
  const Scene scene = BuiltinScene(name).value();
  const auto mesh = MeshSceneSurfaces(scene);
  ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
  EXPECT_GT(mesh->triangles.size(), min_triangles);
  const RayCaster caster(scene.objects);
  const auto stations = PlaceStations(scene, 4, scene.scanner).value();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal;
  int hits = 0, close = 0;
  for (int k = 0; k < 400; ++k) {
    const Vec3 origin = stations[k % stations.size()].position;
    const Ray ray{origin, Vec3(normal(rng), normal(rng), normal(rng)).normalized()};
    CastResult hit;
    const bool cast = caster.Cast(ray, 0, 1e3, hit);
    const double t = NearestHit(*mesh, ray);
    ASSERT_EQ(cast, std::isfinite(t)) << name << " ray " << k;
    if (!cast) continue;
    ++hits;
    EXPECT_NEAR(t, hit.t, 0.02) << name << " ray " << k;
    close += std::abs(t - hit.t) < 0.001;
  }
  std::printf("%s: %zu triangles, %d of %d hits within 1 mm of the scene\n", name.c_str(),
              mesh->triangles.size(), close, hits);
  EXPECT_GT(hits, 380);
  EXPECT_GT(close, 0.95 * hits);
}

TEST(SceneMesh, TheHallsAndThePipeRacksMeshIsTheirScene) {
  ExpectMeshIsTheScene("hall", 10'000);
  ExpectMeshIsTheScene("pipe-rack", 10'000);
}

TEST(SceneMesh, ShapesWithoutABoundedMeshAreNamed) {
  const auto monument = MeshSceneSurfaces(BuiltinScene("monument").value());
  ASSERT_FALSE(monument.ok());
  EXPECT_NE(monument.status().message().find("object 0 (ground) is a plane"), std::string::npos)
      << monument.status().message();
  const auto damaged = MeshSceneSurfaces(BuiltinScene("monument-damaged").value());
  ASSERT_FALSE(damaged.ok());
  EXPECT_NE(damaged.status().message().find("ground"), std::string::npos);
  SceneMeshOptions bad;
  bad.chord_error_m = 0;
  EXPECT_FALSE(MeshSceneSurfaces(BuiltinScene("hall").value(), bad).ok());
  EXPECT_EQ(CircleSegments(1.0, {}), 100u);  // π / acos(1 − 0.0005) = 99.3
}

// The survey: stations on the circle, three targets per gap that both neighbours see within
// about half the spacing, no two gaps' triangles congruent, none level.
TEST(SurveyLayout, EveryGapHasThreeTargetsBothNeighboursSeeNearby) {
  Scene scene = BuiltinScene("monument").value();
  const std::size_t before = scene.objects.size();
  const auto stations = PlanSurvey(scene, 8, scene.scanner);
  ASSERT_TRUE(stations.ok()) << stations.status().ToString();
  ASSERT_EQ(stations->size(), 8u);
  ASSERT_EQ(scene.objects.size(), before + 2 * 3 * 8);
  std::vector<Vec3> centres;
  for (std::size_t k = before; k < scene.objects.size(); ++k)
    if (scene.objects[k].role == "sphere target")
      centres.push_back(std::get<SphereShape>(scene.objects[k].shape).center);
  ASSERT_EQ(centres.size(), 24u);
  const RayCaster caster(scene.objects);
  std::set<std::string> shapes;
  for (int g = 0; g < 8; ++g) {
    const Vec3 c[3] = {centres[3 * g], centres[3 * g + 1], centres[3 * g + 2]};
    EXPECT_GT(std::max({c[0].z(), c[1].z(), c[2].z()}) - std::min({c[0].z(), c[1].z(), c[2].z()}),
              0.3);
    char sides[64];
    std::snprintf(sides, sizeof sides, "%.1f %.1f %.1f", (c[0] - c[1]).norm(), (c[1] - c[2]).norm(),
                  (c[0] - c[2]).norm());
    shapes.insert(sides);
    for (int s : {g, (g + 1) % 8}) {
      const Vec3 origin = (*stations)[s].position;
      for (const Vec3& centre : c) {
        EXPECT_LT((centre - origin).norm(), 15.0) << "gap " << g << " station " << s;
        // The sphere's centre is what the station sees first along the line to it.
        CastResult hit;
        const Vec3 d = (centre - origin).normalized();
        ASSERT_TRUE(caster.Cast({origin, d}, 0, 1e3, hit));
        EXPECT_EQ(scene.objects[hit.object].role, "sphere target") << "gap " << g;
        EXPECT_NEAR(hit.t, (centre - origin).norm() - 0.4, 1e-6);
      }
    }
  }
  EXPECT_EQ(shapes.size(), 8u);
  EXPECT_FALSE(PlanSurvey(scene, 2, scene.scanner).ok());
}

}  // namespace
}  // namespace asbuilt::sim
