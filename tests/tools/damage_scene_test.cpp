// Tests of the simulator's damaged monument (issue 22's test scene): subtractive objects traced
// exactly (a breach deepens the façade by its depth), traced damage volumes against the truth's
// analytic ones, damage cells in the labels and the truth, the undamaged model and its three
// layers as closed meshes with the monument's volume, and scene JSON round trips.
#include <gtest/gtest.h>
#include <oneapi/tbb/task_arena.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "engine/formats/mesh_file_reader.hpp"
#include "tools/simulator/builtin_scenes.hpp"
#include "tools/simulator/bvh.hpp"
#include "tools/simulator/labels_file.hpp"
#include "tools/simulator/scene_json.hpp"
#include "tools/simulator/simulator.hpp"

namespace asbuilt::sim {
namespace {

Scene Damaged() {
  auto scene = BuiltinScene("monument-damaged");
  EXPECT_TRUE(scene.ok()) << scene.status().ToString();
  return std::move(scene).value();
}

// The scene without its damage: the ground and the four terraces (the first five objects).
std::vector<SceneObject> Undamaged(const Scene& scene) {
  std::vector<SceneObject> objects(scene.objects.begin(), scene.objects.begin() + 5);
  for (const SceneObject& o : objects)
    EXPECT_TRUE(o.role == "ground" || o.role == "terrace") << o.name;
  return objects;
}

std::int32_t IdOf(const Scene& scene, const std::string& name) {
  for (std::size_t i = 0; i < scene.objects.size(); ++i)
    if (scene.objects[i].name == name) return static_cast<std::int32_t>(i);
  ADD_FAILURE() << "no object " << name;
  return -1;
}

double CastT(const RayCaster& caster, const Vec3& origin, const Vec3& direction,
             std::int32_t* object = nullptr) {
  CastResult hit;
  EXPECT_TRUE(caster.Cast({origin, direction.normalized()}, 0, 1e3, hit));
  if (object != nullptr) *object = hit.object;
  return hit.t;
}

// ∫∫ (depth with damage − depth without) over a grid of parallel rays: the volume between.
double TracedVolume(const RayCaster& damaged, const RayCaster& intact, const Aabb& box,
                    const Vec3& direction, double step) {
  // Rays along y (across x, z) or along z (across x, y).
  const int axis = std::abs(direction.y()) > 0.5 ? 1 : 2;
  const int a = 0, b = axis == 1 ? 2 : 1;
  double volume = 0;
  for (double p = box.min[a] + 0.5 * step; p < box.max[a]; p += step) {
    for (double q = box.min[b] + 0.5 * step; q < box.max[b]; q += step) {
      Vec3 origin = Vec3::Zero();
      origin[a] = p;
      origin[b] = q;
      origin[axis] = direction[axis] > 0 ? box.min[axis] - 3 : box.max[axis] + 3;
      volume += std::abs(CastT(damaged, origin, direction) - CastT(intact, origin, direction));
    }
  }
  return volume * step * step;
}

TEST(SimulatorDamage, BreachRaysGoDeeperThanTheWallByTheBreachDepth) {
  const Scene scene = Damaged();
  const std::vector<SceneObject> intact_objects = Undamaged(scene);
  const RayCaster damaged(scene.objects), intact(intact_objects);
  const std::int32_t breach = IdOf(scene, "breach");
  // Inside the V notch (apex z = 0.6, 3 m wide at z = 2, centred on x = 6): 1.6 m deeper.
  for (const Vec3& origin : {Vec3(6, -20, 1.0), Vec3(6.8, -20, 1.8), Vec3(5.5, -20, 1.5)}) {
    std::int32_t object = -1;
    const double t = CastT(damaged, origin, Vec3::UnitY(), &object);
    EXPECT_NEAR(t - CastT(intact, origin, Vec3::UnitY()), 1.6, 1e-9) << origin.transpose();
    EXPECT_EQ(object, breach);
  }
  // Below the apex and beside the notch the wall is intact.
  for (const Vec3& origin : {Vec3(6, -20, 0.3), Vec3(8, -20, 1.0)}) {
    std::int32_t object = -1;
    EXPECT_NEAR(CastT(damaged, origin, Vec3::UnitY(), &object), 5.0, 1e-9);
    EXPECT_EQ(object, IdOf(scene, "terrace 1"));
  }
  // The cutter is not a surface in the air: above the terrace a ray passes it unhindered.
  EXPECT_NEAR(CastT(damaged, Vec3(6, -14, 2.3), Vec3::UnitY()), 2.0, 1e-9);
  // Down through the notch's opening the ray reaches its slanted floor, not the terrace top.
  std::int32_t object = -1;
  EXPECT_GT(CastT(damaged, Vec3(6, -14, 5), -Vec3::UnitZ(), &object), 3.0);
  EXPECT_EQ(object, breach);
}

TEST(SimulatorDamage, OverlappingCuttersMakeOneHollowAndATunnelSeesThrough) {
  // A 2 m cube at the origin, a wall behind it at x = 3; cutters along the x axis.
  auto scene_with = [](const std::string& cutters) {
    const std::string text = R"({"objects": [
      {"type": "box", "center": [0, 0, 0], "size": [2, 2, 2]},
      {"type": "plane", "point": [3, 0, 0], "normal": [1, 0, 0]}, )" +
                             cutters + "]}";
    auto scene = ParseSceneText(text, "cutters.json");
    EXPECT_TRUE(scene.ok()) << scene.status().ToString();
    return std::move(scene).value();
  };
  const Scene overlapping = scene_with(
      R"({"type": "box", "center": [-0.85, 0, 0], "size": [1.3, 0.4, 0.4], "subtract_from": [0]},
         {"type": "box", "center": [-0.1, 0, 0], "size": [0.8, 0.4, 0.4], "subtract_from": [0]})");
  const RayCaster caster(overlapping.objects);
  std::int32_t object = -1;
  // Cutter 2's exit at x = −0.2 lies inside cutter 3: the hollow ends at cutter 3's exit, 0.3.
  EXPECT_NEAR(CastT(caster, Vec3(-5, 0, 0), Vec3::UnitX(), &object), 5.3, 1e-9);
  EXPECT_EQ(object, 3);
  EXPECT_NEAR(CastT(caster, Vec3(-5, 0.5, 0), Vec3::UnitX(), &object), 4.0, 1e-9);
  EXPECT_EQ(object, 0);
  const Scene tunnel = scene_with(
      R"({"type": "sphere", "center": [5, 5, 5], "radius": 0.1, "subtract_from": [0]},
         {"type": "box", "center": [0, 0, 0], "size": [2.5, 0.4, 0.4], "subtract_from": [0]})");
  const RayCaster through(tunnel.objects);
  EXPECT_NEAR(CastT(through, Vec3(-5, 0, 0), Vec3::UnitX(), &object), 8.0, 1e-9);
  EXPECT_EQ(object, 1);  // the wall behind the cube
  // A height-field block cut by a sphere centred on its flat top: a hemispherical pit.
  const auto pit = ParseSceneText(R"({"objects": [
      {"type": "heightfield", "origin": [-2, -2, 0], "size": [4, 4], "base": 1,
       "heights": [[0, 0], [0, 0]]},
      {"type": "sphere", "center": [0, 0, 0], "radius": 0.5, "subtract_from": [0]}]})",
                                  "pit.json");
  ASSERT_TRUE(pit.ok()) << pit.status().ToString();
  const RayCaster pit_caster(pit->objects);
  EXPECT_NEAR(CastT(pit_caster, Vec3(0, 0, 3), -Vec3::UnitZ(), &object), 3.5, 1e-9);
  EXPECT_EQ(object, 1);
  EXPECT_NEAR(CastT(pit_caster, Vec3(0.3, 0, 3), -Vec3::UnitZ(), &object), 3.4, 1e-9);
  EXPECT_NEAR(CastT(pit_caster, Vec3(1, 0, 3), -Vec3::UnitZ(), &object), 3.0, 1e-9);
  EXPECT_EQ(object, 0);
}

TEST(SimulatorDamage, TracedVolumesEqualTheTruthsAnalyticOnes) {
  const Scene scene = Damaged();
  const std::vector<SceneObject> intact_objects = Undamaged(scene);
  const RayCaster damaged(scene.objects), intact(intact_objects);
  const auto& breach = scene.objects[IdOf(scene, "breach")].damage;
  const auto& cavity = scene.objects[IdOf(scene, "cavity")].damage;
  const auto& ramp = scene.objects[IdOf(scene, "ramp")].damage;
  ASSERT_TRUE(breach && cavity && ramp);
  EXPECT_EQ(breach->kind, "removed");
  EXPECT_EQ(cavity->kind, "removed");
  EXPECT_EQ(ramp->kind, "added");
  EXPECT_NEAR(breach->volume_m3, 0.5 * 3.0 * 1.4 * 1.6, 1e-12);
  EXPECT_NEAR(cavity->volume_m3, 2.0 / 3.0 * M_PI * 0.6 * 0.6 * 0.6, 1e-12);
  EXPECT_NEAR(ramp->volume_m3, 0.5 * 1.5 * 4.0 * 3.0, 1e-12);
  // The traced geometry holds those volumes (grid quadrature: ≤ 0.5 %).
  EXPECT_NEAR(TracedVolume(damaged, intact, breach->box, Vec3::UnitY(), 0.01), breach->volume_m3,
              0.005 * breach->volume_m3);
  EXPECT_NEAR(TracedVolume(damaged, intact, cavity->box, Vec3::UnitY(), 0.005), cavity->volume_m3,
              0.005 * cavity->volume_m3);
  EXPECT_NEAR(TracedVolume(damaged, intact, ramp->box, -Vec3::UnitZ(), 0.01), ramp->volume_m3,
              0.005 * ramp->volume_m3);
}

TEST(SimulatorDamage, LabelsAndTruthMarkTheCellsThatSeeEachRegion) {
  const Scene scene = Damaged();
  ScannerSettings settings;
  settings.columns = 720;
  settings.rows = 300;
  auto stations = PlaceStations(scene, 2, settings);
  ASSERT_TRUE(stations.ok());
  StringSink ptx, labels;
  Result<std::vector<StationStats>> stats = Status::Internal("not run");
  oneapi::tbb::task_arena(2).execute(
      [&] { stats = Simulate(scene, *stations, SimulationOptions{}, ptx, &labels); });
  ASSERT_TRUE(stats.ok()) << stats.status().ToString();
  const std::string path = testing::TempDir() + "damage_labels.bin";
  std::ofstream(path, std::ios::binary) << labels.data();
  const auto scans = ReadLabelsFile(path);
  ASSERT_TRUE(scans.ok()) << scans.status().ToString();
  const nlohmann::json truth = TruthJson(scene, *stations, *stats, {1, "-", path});
  ASSERT_EQ(truth["damage"].size(), 3u);
  const RayCaster caster(scene.objects);
  for (const nlohmann::json& region : truth["damage"]) {
    const std::int32_t id = region["id"];
    const Aabb box = scene.objects[id].damage->box.Padded(1e-6);
    std::uint64_t total = 0;
    for (std::size_t s = 0; s < scans->size(); ++s) {
      const StationGrid grid((*stations)[s]);
      std::uint64_t cells = 0;
      for (std::size_t i = 0; i < (*scans)[s].labels.size(); ++i) {
        const std::int32_t label = (*scans)[s].labels[i];
        if (label == kLabelNoReturn || (label & kLabelOutlierBit) != 0) continue;
        if ((label & kLabelObjectMask) != id) continue;
        ++cells;
        // The cell's true surface point lies in the region's box.
        const auto column = static_cast<std::uint32_t>(i / (*scans)[s].rows);
        const auto row = static_cast<std::uint32_t>(i % (*scans)[s].rows);
        const GeoSample geo = CastBeam(caster, (*stations)[s], grid, column, row);
        ASSERT_EQ(geo.object, id);
        const Vec3 p = (*stations)[s].position + geo.range * grid.WorldDirection(column, row);
        EXPECT_TRUE((p.array() >= box.min.array()).all() && (p.array() <= box.max.array()).all())
            << region["name"] << " " << p.transpose();
      }
      EXPECT_EQ(region["cells"][s].get<std::uint64_t>(), cells) << region["name"];
      total += cells;
    }
    EXPECT_GT(total, 50u) << region["name"];
  }
}

// Closed and consistently oriented: every directed edge once, and its reverse once.
void ExpectClosed(const std::vector<std::array<double, 3>>& vertices,
                  const std::vector<std::array<std::uint32_t, 3>>& triangles, double* volume) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  *volume = 0;
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k)
      ++edges[{t[k], t[(k + 1) % 3]}];
    const Vec3 a(vertices[t[0]].data()), b(vertices[t[1]].data()), c(vertices[t[2]].data());
    *volume += a.dot(b.cross(c)) / 6.0;  // divergence theorem
  }
  for (const auto& [edge, count] : edges) {
    EXPECT_EQ(count, 1);
    const auto reverse = edges.find({edge.second, edge.first});
    EXPECT_TRUE(reverse != edges.end() && reverse->second == 1);
  }
}

TEST(SimulatorDamage, UndamagedModelIsTheMonumentAsAClosedSolid) {
  const Scene scene = Damaged();
  ASSERT_TRUE(scene.model.has_value());
  const SlabModel& model = *scene.model;
  const ClosedMesh mesh = BuildSlabMesh(model, 0, model.slabs.size());
  std::vector<std::array<double, 3>> vertices;
  for (const Vec3& v : mesh.vertices)
    vertices.push_back({v.x(), v.y(), v.z()});
  double volume = 0;
  ExpectClosed(vertices, mesh.triangles, &volume);
  EXPECT_NEAR(volume, 2.0 * (900 + 576 + 324 + 144), 1e-9);
  EXPECT_NEAR(SlabVolume(model, 0, model.slabs.size()), volume, 1e-9);
  // The mesh is the undamaged scene's surface: rays from the station area hit both at one range.
  std::vector<SceneObject> terraces = Undamaged(scene);
  terraces.erase(terraces.begin());  // not the ground
  const RayCaster intact(terraces);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  int hits = 0;
  for (int k = 0; k < 2000; ++k) {
    const Vec3 origin(-12 + 24 * unit(rng), -25 + 5 * unit(rng), 1.6);
    const Vec3 target(-15 + 30 * unit(rng), -15 + 30 * unit(rng), 8.5 * unit(rng));
    const Ray ray{origin, (target - origin).normalized()};
    double best = kInfinity;
    for (const auto& t : mesh.triangles) {  // Möller–Trumbore
      const Vec3 a = mesh.vertices[t[0]], e1 = mesh.vertices[t[1]] - a,
                 e2 = mesh.vertices[t[2]] - a;
      const Vec3 p = ray.direction.cross(e2);
      const double det = e1.dot(p);
      if (std::abs(det) < 1e-14) continue;
      const Vec3 s = ray.origin - a;
      const double u = s.dot(p) / det, v = ray.direction.dot(s.cross(e1)) / det;
      const double t_hit = e2.dot(s.cross(e1)) / det;
      if (u >= 0 && v >= 0 && u + v <= 1 && t_hit > 0) best = std::min(best, t_hit);
    }
    CastResult hit;
    const bool cast = intact.Cast(ray, 0, 1e3, hit);
    ASSERT_EQ(cast, std::isfinite(best)) << k;
    if (cast) {
      EXPECT_NEAR(hit.t, best, 1e-9);
    }
    hits += cast;
  }
  EXPECT_GT(hits, 1000);
}

TEST(SimulatorDamage, ThreeLayersAreClosedAndAddUpToTheWhole) {
  const Scene scene = Damaged();
  const SlabModel& model = *scene.model;
  ASSERT_EQ(model.layer_ends.size(), 3u);
  double sum = 0;
  std::size_t first = 0;
  for (std::size_t end : model.layer_ends) {
    const ClosedMesh mesh = BuildSlabMesh(model, first, end);
    std::vector<std::array<double, 3>> vertices;
    for (const Vec3& v : mesh.vertices)
      vertices.push_back({v.x(), v.y(), v.z()});
    double volume = 0;
    ExpectClosed(vertices, mesh.triangles, &volume);
    EXPECT_NEAR(volume, SlabVolume(model, first, end), 1e-9);
    sum += volume;
    first = end;
  }
  const double whole = SlabVolume(model, 0, model.slabs.size());
  EXPECT_NEAR(sum, whole, 1e-9 * whole);
}

TEST(SimulatorDamage, SceneJsonRoundTripsAndRejectsBadSubtractions) {
  const Scene scene = Damaged();
  ScannerSettings settings;
  settings.columns = 120;
  settings.rows = 50;
  auto stations = PlaceStations(scene, 1, settings);
  ASSERT_TRUE(stations.ok());
  auto run = [&](const Scene& s) {
    StringSink ptx;
    Result<std::vector<StationStats>> stats = Status::Internal("not run");
    oneapi::tbb::task_arena(2).execute(
        [&] { stats = Simulate(s, *stations, SimulationOptions{}, ptx, nullptr); });
    EXPECT_TRUE(stats.ok());
    return ptx.data();
  };
  const std::string text = SceneToJson(scene).dump();
  auto reloaded = ParseSceneText(text, "damaged.json");
  ASSERT_TRUE(reloaded.ok()) << reloaded.status().ToString();
  EXPECT_EQ(reloaded->objects[IdOf(scene, "ramp")].damage->volume_m3, 9.0);
  EXPECT_TRUE(run(scene) == run(*reloaded));
  // A plane cannot be cut: the error names the file and the objects.
  const std::string bad =
      R"({"objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1]},
    {"type": "sphere", "center": [0, 0, 0], "radius": 1, "subtract_from": [0]}]})";
  const auto error = ParseSceneText(bad, "bad.json");
  ASSERT_FALSE(error.ok());
  EXPECT_NE(error.status().message().find("bad.json: /objects"), std::string::npos)
      << error.status().message();
  EXPECT_NE(error.status().message().find("not a closed solid"), std::string::npos);
  const std::string concave = R"({"objects": [{"type": "prism", "extrude": [0, 0, 1],
    "vertices": [[0, 0, 0], [2, 0, 0], [1, 0.2, 0], [2, 2, 0], [0, 2, 0]]}]})";
  const auto concave_error = ParseSceneText(concave, "c.json");
  ASSERT_FALSE(concave_error.ok());
  EXPECT_NE(concave_error.status().message().find("not convex"), std::string::npos);
}

#ifdef ASBUILT_CLI
TEST(SimulatorDamage, CliWritesTheModelAndLayersAsClosedMeshFiles) {
  const std::string dir = testing::TempDir() + "damage_cli";
  std::filesystem::remove_all(dir);
  const std::string command = std::string(ASBUILT_CLI) +
                              " simulate --scene monument-damaged --stations 1 --grid 36x15 -o " +
                              dir + ".ptx --model-out " + dir + "/monument.off --layers-out " +
                              dir + "/layers -q";
  std::filesystem::create_directories(dir);
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  auto whole = ReadMeshFile(dir + "/monument.off");
  ASSERT_TRUE(whole.ok()) << whole.status().ToString();
  double volume = 0;
  ExpectClosed(whole->vertices, whole->triangles, &volume);
  EXPECT_NEAR(volume, 3888.0, 1e-6);
  double sum = 0;
  for (int k = 1; k <= 3; ++k) {
    auto layer = ReadMeshFile(dir + "/layers/layer-" + std::to_string(k) + ".off");
    ASSERT_TRUE(layer.ok()) << layer.status().ToString();
    double v = 0;
    ExpectClosed(layer->vertices, layer->triangles, &v);
    sum += v;
  }
  EXPECT_NEAR(sum, volume, 1e-9 * volume);
  // A scene without a solid or a bounded surface (the monument's ground plane, height fields)
  // says so; one without layers too.
  const std::string no_model = std::string(ASBUILT_CLI) +
                               " simulate --scene monument --grid 10x5 -o /dev/null --model-out " +
                               dir + "/t.off -q 2>/dev/null";
  EXPECT_NE(std::system(no_model.c_str()), 0);
  const std::string no_layers = std::string(ASBUILT_CLI) +
                                " simulate --scene hall --grid 10x5 -o /dev/null --layers-out " +
                                dir + "/l -q 2>/dev/null";
  EXPECT_NE(std::system(no_layers.c_str()), 0);
}
#endif

}  // namespace
}  // namespace asbuilt::sim
