// Seed 001 §4.8: H = S − G* and S ∪ G* by CGAL corefinement, with exact volumes on boxes, both
// kernels; the inputs' errors (a region away from the model, a self-intersecting input) named; the
// monument minus its breach removes the analytic volume.
#include "algorithms/update/solid_boolean.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/algorithms/update/analytic_meshes.hpp"
#include "tests/algorithms/update/test_meshes.hpp"
#include "tools/simulator/builtin_scenes.hpp"
#include "tools/simulator/slab_model.hpp"

namespace asbuilt {
namespace {

using testing::BoxMesh;

UpdateRegion Region(TriangleMesh mesh, RegionSide side, std::string name = "") {
  return UpdateRegion{std::move(mesh), side, std::move(name)};
}

void ExpectValid(const SolidUpdate& update) {
  EXPECT_TRUE(update.report.Valid()) << update.report.Summary();
  EXPECT_EQ(CountUnpairedEdges(update.mesh), 0u);
}

class SolidBooleanKernels : public ::testing::TestWithParam<BooleanKernel> {};

TEST_P(SolidBooleanKernels, BoxMinusBoxRemovesTheExactVolume) {
  const TriangleMesh s = BoxMesh({0, 0, 0}, {2, 2, 2});
  const std::vector<UpdateRegion> g = {
      Region(BoxMesh({1.5, 0.5, 0.5}, {3, 1.5, 1.25}), RegionSide::kRemoved, "notch")};
  SolidUpdateOptions options;
  options.kernel = GetParam();
  Result<SolidUpdate> h = UpdateSolid(s, g, options);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  ExpectValid(h.value());
  ASSERT_EQ(h.value().regions.size(), 1u);
  EXPECT_EQ(h.value().regions[0].name, "notch");
  EXPECT_NEAR(h.value().regions[0].volume, 0.5 * 1 * 0.75, 1e-12);
  EXPECT_NEAR(h.value().volume_before, 8, 1e-12);
  EXPECT_NEAR(h.value().volume_after, 8 - 0.375, 1e-12);
}

TEST_P(SolidBooleanKernels, UnionAddsTheExactVolume) {
  const TriangleMesh s = BoxMesh({0, 0, 0}, {2, 2, 2});
  const std::vector<UpdateRegion> g = {
      Region(BoxMesh({1.5, 0.5, 0.5}, {3, 1.5, 1.25}), RegionSide::kAdded)};
  SolidUpdateOptions options;
  options.kernel = GetParam();
  Result<SolidUpdate> h = UpdateSolid(s, g, options);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  ExpectValid(h.value());
  EXPECT_EQ(h.value().regions[0].name, "region 1");
  EXPECT_NEAR(h.value().regions[0].volume, 1 * 1 * 0.75, 1e-12);
  EXPECT_NEAR(h.value().volume_after, 8.75, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(SolidBoolean, SolidBooleanKernels,
                         ::testing::Values(BooleanKernel::kEpick, BooleanKernel::kEpeck));

TEST(SolidBoolean, SeveralRegionsInOneCallEachWithItsVolume) {
  const TriangleMesh s = BoxMesh({0, 0, 0}, {4, 4, 4});
  const std::vector<UpdateRegion> g = {
      Region(BoxMesh({-1, 1, 1}, {1, 2, 2}), RegionSide::kRemoved, "notch"),
      Region(BoxMesh({3, 3, 3}, {5, 5, 5}), RegionSide::kRemoved, "corner"),
      Region(BoxMesh({1, 1, 3.5}, {2, 2, 5}), RegionSide::kAdded, "chimney"),
      Region(test::SphereMesh(0.5, 12, 24, {2.01, 2.02, 0.03}), RegionSide::kRemoved, "pit")};
  Result<SolidUpdate> h = UpdateSolid(s, g);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  ExpectValid(h.value());
  ASSERT_EQ(h.value().regions.size(), 4u);
  EXPECT_NEAR(h.value().regions[0].volume, 1, 1e-12);
  EXPECT_NEAR(h.value().regions[1].volume, 1, 1e-12);
  EXPECT_NEAR(h.value().regions[2].volume, 1, 1e-12);
  // Somewhat more than half the pit's sphere lies inside the box (its centre 0.03 above the floor).
  EXPECT_GT(h.value().regions[3].volume, 0.5 * SignedVolume(g[3].mesh));
  EXPECT_LT(h.value().regions[3].volume, 0.6 * SignedVolume(g[3].mesh));
  EXPECT_NEAR(h.value().volume_after, 64 - 1 - 1 + 1 - h.value().regions[3].volume, 1e-9);
  EXPECT_NEAR(SignedVolume(h.value().mesh), h.value().volume_after, 1e-12);
}

// A sphere whose meridian vertices lie 6e-17 off the box's face x = 0 (sin and cos of π/2): CGAL's
// corefinement on such near-degenerate contact either gives a valid H or a clear error — never a
// broken solid.
TEST(SolidBoolean, NearDegenerateContactEndsValidOrInAClearError) {
  const TriangleMesh s = BoxMesh({0, 0, 0}, {4, 4, 4});
  const std::vector<UpdateRegion> g = {
      Region(test::SphereMesh(1, 24, 48, {0, 2, 2}), RegionSide::kRemoved, "on the face")};
  ASSERT_NE(g[0].mesh.vertices[13][0], 0.0);
  ASSERT_LT(std::abs(g[0].mesh.vertices[13][0]), 1e-15);
  int valid = 0;
  for (const BooleanKernel kernel : {BooleanKernel::kEpick, BooleanKernel::kEpeck}) {
    SolidUpdateOptions options;
    options.kernel = kernel;
    Result<SolidUpdate> h = UpdateSolid(s, g, options);
    if (h.ok()) {
      ExpectValid(h.value());
      ++valid;
      continue;
    }
    EXPECT_EQ(h.status().code(), StatusCode::kUnsupported);
    EXPECT_TRUE(h.status().message().find("is not valid after the Boolean") != std::string::npos ||
                h.status().message().find("CGAL") != std::string::npos)
        << h.status().message();
  }
  RecordProperty("valid_kernels", valid);
}

TEST(SolidBoolean, RegionAwayFromTheModelIsAnError) {
  // Far away; and in the hole of a torus, where the bounding boxes overlap.
  const TriangleMesh box = BoxMesh({0, 0, 0}, {1, 1, 1}), torus = test::TorusMesh(1, 0.1, 24, 12);
  const std::vector<std::pair<TriangleMesh, TriangleMesh>> cases = {
      {box, test::SphereMesh(0.2, 8, 16, {5, 0, 0})}, {torus, test::SphereMesh(0.2, 8, 16)}};
  for (const auto& [s, away] : cases) {
    const std::vector<UpdateRegion> g = {
        Region(test::SphereMesh(0.3, 8, 16, s.vertices[0]), RegionSide::kRemoved),
        Region(away, RegionSide::kRemoved)};
    Result<SolidUpdate> h = UpdateSolid(s, g);
    ASSERT_FALSE(h.ok());
    EXPECT_EQ(h.status().code(), StatusCode::kBadInput);
    EXPECT_NE(h.status().message().find("region 2 does not touch the model"), std::string::npos)
        << h.status().message();
  }
}

TEST(SolidBoolean, RegionOnlyTouchingOrInsideChangesNothingAndSaysSo) {
  const TriangleMesh s = BoxMesh({0, 0, 0}, {1, 1, 1});
  const std::vector<UpdateRegion> touching = {
      Region(BoxMesh({1, 0.2, 0.2}, {2, 0.8, 0.8}), RegionSide::kRemoved)};
  Result<SolidUpdate> h = UpdateSolid(s, touching);
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.status().message().find("region 1 removes no material"), std::string::npos)
      << h.status().message();
  const std::vector<UpdateRegion> inside = {
      Region(BoxMesh({0.2, 0.2, 0.2}, {0.8, 0.8, 0.8}), RegionSide::kAdded)};
  h = UpdateSolid(s, inside);
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.status().message().find("region 1 adds no material"), std::string::npos)
      << h.status().message();
  const std::vector<UpdateRegion> all = {
      Region(BoxMesh({-1, -1, -1}, {2, 2, 2}), RegionSide::kRemoved)};
  h = UpdateSolid(s, all);
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.status().message().find("removes the whole model"), std::string::npos)
      << h.status().message();
  SolidUpdateOptions skip;
  skip.skip_untouched = true;
  h = UpdateSolid(s, touching, skip);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  EXPECT_FALSE(h.value().regions[0].touched);
  EXPECT_NEAR(h.value().volume_after, 1, 1e-12);
}

// A removed G* wholly inside S would leave an enclosed void (an inward-wound shell in H, which
// validity refuses): it is said as such, or with skip_failed left out with that reason while the
// next region is applied.
TEST(SolidBoolean, ARemovedRegionWhollyInsideTheModelIsAVoidAndIsRefused) {
  const TriangleMesh s = BoxMesh({0, 0, 0}, {1, 1, 1});
  const std::vector<UpdateRegion> g = {
      Region(BoxMesh({0.2, 0.2, 0.2}, {0.4, 0.4, 0.4}), RegionSide::kRemoved, "void"),
      Region(BoxMesh({0.5, 0.5, 0.5}, {2, 2, 2}), RegionSide::kRemoved, "corner")};
  Result<SolidUpdate> h = UpdateSolid(s, g);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.status().code(), StatusCode::kBadInput);
  EXPECT_NE(h.status().message().find("region 1 'void' lies wholly inside the model"),
            std::string::npos)
      << h.status().message();
  SolidUpdateOptions skip;
  skip.skip_failed = true;
  h = UpdateSolid(s, g, skip);
  ASSERT_TRUE(h.ok()) << h.status().ToString();
  ExpectValid(h.value());
  EXPECT_FALSE(h.value().regions[0].touched);
  EXPECT_NE(h.value().regions[0].error.find("enclosed void"), std::string::npos);
  EXPECT_EQ(h.value().regions[0].volume, 0);
  EXPECT_TRUE(h.value().regions[1].touched);
  EXPECT_TRUE(h.value().regions[1].error.empty());
  EXPECT_NEAR(h.value().regions[1].volume, 0.125, 1e-12);
  EXPECT_NEAR(h.value().volume_after, 0.875, 1e-12);
}

TEST(SolidBoolean, SelfIntersectingInputIsAnErrorNamingIt) {
  TriangleMesh crossed = BoxMesh({0.5, 0.5, 0.5}, {1.5, 1.5, 1.5});
  crossed.Append(BoxMesh({1, 1, 1}, {2, 2, 2}));  // two boxes through each other
  const TriangleMesh s = BoxMesh({0, 0, 0}, {1.2, 1.2, 1.2});
  const std::vector<UpdateRegion> g = {Region(BoxMesh({1, 0, 0}, {2, 1, 1}), RegionSide::kRemoved),
                                       Region(crossed, RegionSide::kRemoved, "crossed")};
  Result<SolidUpdate> h = UpdateSolid(s, g);
  ASSERT_FALSE(h.ok());
  EXPECT_EQ(h.status().code(), StatusCode::kBadInput);
  EXPECT_NE(h.status().message().find("region 2 'crossed' is not a valid solid mesh"),
            std::string::npos)
      << h.status().message();
  EXPECT_NE(h.status().message().find("self-intersections"), std::string::npos);
  // The model itself.
  h = UpdateSolid(crossed, std::vector<UpdateRegion>{Region(s, RegionSide::kRemoved)});
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.status().message().find("the model is not a valid solid mesh (seed 001 3.2.2.2): "
                                      "self-intersections"),
            std::string::npos)
      << h.status().message();
}

TEST(SolidBoolean, OpenRegionIsAnErrorNamingTheGap) {
  TriangleMesh open = BoxMesh({0.5, 0.5, 0.5}, {1.5, 1.5, 1.5});
  open.triangles.pop_back();
  Result<SolidUpdate> h = UpdateSolid(BoxMesh({0, 0, 0}, {1, 1, 1}),
                                      std::vector<UpdateRegion>{Region(open, RegionSide::kAdded)});
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.status().message().find("region 1 is not a valid solid mesh"), std::string::npos);
  EXPECT_NE(h.status().message().find("gaps: 3 border edges in 1 loop"), std::string::npos)
      << h.status().message();
}

// The simulator's undamaged monument (its --model-out) and the breach's cutter as the simulator
// cuts it: a V prism through the façade y = −15 of terrace 1, 3 m wide at the top z = 2, apex at
// z = 0.6, 1.6 m deep, reaching 0.5 m beyond the façade and above the top.
TEST(SolidBoolean, MonumentMinusBreachRemovesTheAnalyticVolume) {
  Result<sim::Scene> scene = sim::BuiltinScene("monument-damaged");
  ASSERT_TRUE(scene.ok() && scene.value().model);
  const sim::SlabModel& model = *scene.value().model;
  const sim::ClosedMesh built = sim::BuildSlabMesh(model, 0, model.slabs.size());
  TriangleMesh s;
  for (const auto& v : built.vertices)
    s.vertices.push_back({v.x(), v.y(), v.z()});
  s.triangles = built.triangles;
  const double x = 6, front = -15, apex = 0.6, width = 3, depth = 1.6, over = 0.5;
  const double half_top = 0.5 * width / (2 - apex) * (2 + over - apex);
  TriangleMesh prism;
  prism.vertices = {{x, front - over, apex},
                    {x + half_top, front - over, 2 + over},
                    {x - half_top, front - over, 2 + over},
                    {x, front + depth, apex},
                    {x + half_top, front + depth, 2 + over},
                    {x - half_top, front + depth, 2 + over}};
  // Outward: the near end (−y), the far end (+y), and the three sides.
  prism.triangles = {{0, 1, 2}, {3, 5, 4}, {0, 4, 1}, {0, 3, 4},
                     {1, 5, 2}, {1, 4, 5}, {2, 3, 0}, {2, 5, 3}};
  ASSERT_GT(SignedVolume(prism), 0);
  for (const BooleanKernel kernel : {BooleanKernel::kEpick, BooleanKernel::kEpeck}) {
    SolidUpdateOptions options;
    options.kernel = kernel;
    Result<SolidUpdate> h = UpdateSolid(
        s, std::vector<UpdateRegion>{Region(prism, RegionSide::kRemoved, "breach")}, options);
    ASSERT_TRUE(h.ok()) << h.status().ToString();
    ExpectValid(h.value());
    EXPECT_NEAR(h.value().volume_before, 3888, 1e-9);
    EXPECT_NEAR(h.value().regions[0].volume, 0.5 * width * (2 - apex) * depth, 1e-6);
    EXPECT_NEAR(h.value().regions[0].volume, 3.36, 1e-6);
  }
}

}  // namespace
}  // namespace asbuilt
