// Seed 001 §5.2: the monument's three layers (the simulator's --layers-out) cut by one G* box
// through two of them: every layer closed and valid, the internal boundary kept, and the layers'
// volumes adding up to H = S − G*'s within 1e-6 relative.
#include "algorithms/update/layered_update.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/algorithms/update/analytic_meshes.hpp"
#include "tools/simulator/builtin_scenes.hpp"
#include "tools/simulator/slab_model.hpp"

namespace asbuilt {
namespace {

using testing::BoxMesh;

TriangleMesh SlabMesh(const sim::SlabModel& model, std::size_t first, std::size_t end) {
  const sim::ClosedMesh built = sim::BuildSlabMesh(model, first, end);
  TriangleMesh m;
  for (const auto& v : built.vertices)
    m.vertices.push_back({v.x(), v.y(), v.z()});
  m.triangles = built.triangles;
  return m;
}

struct Monument {
  TriangleMesh whole;
  std::vector<Layer> layers;
};

Monument MonumentModel() {
  Monument m;
  const Result<sim::Scene> scene = sim::BuiltinScene("monument-damaged");
  const sim::SlabModel& model = *scene.value().model;
  m.whole = SlabMesh(model, 0, model.slabs.size());
  std::size_t first = 0;
  for (const std::size_t end : model.layer_ends) {
    m.layers.push_back(Layer{SlabMesh(model, first, end), ""});
    first = end;
  }
  return m;
}

// Area of the triangles in the plane z = c whose normal is `up` (+1) or down (−1).
double AreaOnPlane(const TriangleMesh& m, double c, int up) {
  double area = 0;
  for (const auto& t : m.triangles) {
    const Vec3 &a = m.vertices[t[0]], &b = m.vertices[t[1]], &d = m.vertices[t[2]];
    if (std::abs(a[2] - c) > 1e-9 || std::abs(b[2] - c) > 1e-9 || std::abs(d[2] - c) > 1e-9)
      continue;
    const double z = 0.5 * ((b[0] - a[0]) * (d[1] - a[1]) - (b[1] - a[1]) * (d[0] - a[0]));
    if (z * up > 0) area += std::abs(z);
  }
  return area;
}

TEST(LayeredUpdate, BoxThroughTwoLayersKeepsEachClosedAndTheBoundary) {
  const Monument m = MonumentModel();
  ASSERT_EQ(m.layers.size(), 3u);
  // Layer 1: [-15, 15]² × [0, 2]; layer 2: [-12, 12]² × [2, 4]. The box reaches 1 m into each:
  // 4 × 4 × 1 of layer 1 and 3 × 3 × 1 of layer 2.
  const std::vector<UpdateRegion> g = {
      UpdateRegion{BoxMesh({9, -13, 1}, {13, -9, 3}), RegionSide::kRemoved, "box"}};
  Result<LayeredUpdate> layered = UpdateLayers(m.layers, g);
  ASSERT_TRUE(layered.ok()) << layered.status().ToString();
  const LayeredUpdate& u = layered.value();
  ASSERT_EQ(u.layers.size(), 3u);
  for (const SolidUpdate& layer : u.layers) {
    EXPECT_TRUE(layer.report.Valid()) << layer.report.Summary();
    EXPECT_EQ(CountUnpairedEdges(layer.mesh), 0u);
  }
  EXPECT_NEAR(u.layers[0].volume_before - u.layers[0].volume_after, 16, 1e-9);
  EXPECT_NEAR(u.layers[1].volume_before - u.layers[1].volume_after, 9, 1e-9);
  EXPECT_NEAR(u.layers[2].volume_after, 936, 1e-9);
  EXPECT_NEAR(u.regions[0].volume, 25, 1e-9);
  EXPECT_NEAR(u.volume_before, 3888, 1e-9);
  // The whole model minus the same box: the layers add up to it.
  Result<SolidUpdate> h = UpdateSolid(m.whole, g);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  EXPECT_NEAR(u.volume_after, h.value().volume_after, 1e-6 * h.value().volume_after);
  EXPECT_NEAR(h.value().volume_after, 3888 - 25, 1e-9);
  // The internal boundary z = 2 between layers 1 and 2: layer 2's bottom (24² less the box's 3 × 3)
  // is the part of layer 1's top it stands on, on both sides.
  const double bottom2 = AreaOnPlane(u.layers[1].mesh, 2, -1);
  EXPECT_NEAR(bottom2, 24 * 24 - 9, 1e-9);
  EXPECT_NEAR(AreaOnPlane(u.layers[0].mesh, 2, +1), 30 * 30 - 16, 1e-9);
}

TEST(LayeredUpdate, AddedRegionJoinsTheLayerItTouches) {
  const Monument m = MonumentModel();
  // The ramp of monument-damaged: a wedge against the façade y = −15 of layer 1.
  TriangleMesh ramp;
  ramp.vertices = {{-9, -15, 0}, {-9, -15, 1.5}, {-9, -19, 0},
                   {-6, -15, 0}, {-6, -15, 1.5}, {-6, -19, 0}};
  ramp.triangles = {{0, 2, 1}, {3, 4, 5}, {0, 1, 4}, {0, 4, 3},
                    {1, 2, 5}, {1, 5, 4}, {2, 0, 3}, {2, 3, 5}};
  if (SignedVolume(ramp) < 0)
    for (auto& t : ramp.triangles)
      std::swap(t[1], t[2]);
  const std::vector<UpdateRegion> g = {UpdateRegion{ramp, RegionSide::kAdded, "ramp"}};
  Result<LayeredUpdate> layered = UpdateLayers(m.layers, g);
  ASSERT_TRUE(layered.ok()) << layered.status().ToString();
  EXPECT_NEAR(layered.value().layers[0].volume_after, 1800 + 9, 1e-9);
  EXPECT_NEAR(layered.value().layers[1].volume_after, 1152, 1e-9);
  EXPECT_NEAR(layered.value().regions[0].volume, 9, 1e-9);
  for (const SolidUpdate& layer : layered.value().layers)
    EXPECT_TRUE(layer.report.Valid()) << layer.report.Summary();
  // Added material reaching two layers is refused, naming both.
  const std::vector<UpdateRegion> tall = {
      UpdateRegion{BoxMesh({-2, -16, 1}, {2, -11, 3}), RegionSide::kAdded, "tall"}};
  layered = UpdateLayers(m.layers, tall);
  ASSERT_FALSE(layered.ok());
  EXPECT_NE(layered.status().message().find("touches layer 1 and layer 2"), std::string::npos)
      << layered.status().message();
}

TEST(LayeredUpdate, RegionReachingNoLayerIsAnError) {
  const Monument m = MonumentModel();
  const std::vector<UpdateRegion> g = {
      UpdateRegion{BoxMesh({40, 40, 0}, {41, 41, 1}), RegionSide::kRemoved, ""}};
  Result<LayeredUpdate> layered = UpdateLayers(m.layers, g);
  ASSERT_FALSE(layered.ok());
  EXPECT_NE(layered.status().message().find("region 1 does not touch the model"), std::string::npos)
      << layered.status().message();
}

}  // namespace
}  // namespace asbuilt
