// CloseRegion (seed 001 §4.6): a spherical dent closed by criterion 1 bounds the cap's volume and
// the offset prism; a bump of added material likewise, its cover inside the model; a wavy border
// takes criterion 2; a small hole is filled and a dangling fin cut off, both counted; degenerate,
// closed and wrongly sided patches are clear errors.
#include "algorithms/update/region_closing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "algorithms/update/distance_field.hpp"
#include "algorithms/update/mesh_validity.hpp"
#include "tests/algorithms/update/patch_meshes.hpp"
#include "tests/algorithms/update/test_meshes.hpp"

namespace asbuilt {
namespace {

using testing::CapPatch;
using testing::CapVolume;

void ExpectValid(const TriangleMesh& mesh) {
  const auto report = CheckMeshValidity(mesh);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_TRUE(report->Valid()) << report->Summary();
}

TEST(RegionClosing, SphericalDentBoundsCapPlusOffsetPrism) {
  const double a = 1.0, h = 0.3;
  const auto closed = CloseRegion(CapPatch(a, h, 64, 256), RegionSide::kRemoved);
  ASSERT_TRUE(closed.ok()) << closed.status().ToString();
  const CloseReport& r = closed->report;
  ExpectValid(closed->mesh);
  EXPECT_EQ(r.criterion, 1);
  EXPECT_EQ(r.loops.size(), 1u);
  EXPECT_EQ(r.boundary_vertices, 256u);
  EXPECT_NEAR(r.perimeter, 2 * std::numbers::pi * a, 1e-3);
  EXPECT_NEAR(r.offset, 0.02 * r.perimeter, 1e-12);  // the seed's 2 % of the perimeter
  EXPECT_NEAR(r.plane_rms, 0, 1e-12);
  EXPECT_GT(r.plane_normal[2], 0.999);  // removed: the cover outside the model, in the air above
  EXPECT_EQ(r.gaps_filled + r.degenerate_dropped + r.components_dropped + r.vertices_split, 0u);
  const double expected = CapVolume(a, h) + std::numbers::pi * a * a * r.offset;
  EXPECT_NEAR(r.volume, expected, 1e-3 * expected);
  EXPECT_DOUBLE_EQ(r.volume, SignedVolume(closed->mesh));
  // Every vertex of the cover lies on z = d.
  for (std::size_t i = closed->mesh.vertices.size() - 256; i < closed->mesh.vertices.size(); ++i)
    EXPECT_NEAR(closed->mesh.vertices[i][2], r.offset, 1e-12);
}

TEST(RegionClosing, AddedBumpPutsTheCoverInsideTheModel) {
  const double a = 2.0, h = 0.5;
  CloseParams params;
  params.offset = 0.25;
  const auto closed = CloseRegion(CapPatch(a, h, 48, 192, false), RegionSide::kAdded, params);
  ASSERT_TRUE(closed.ok()) << closed.status().ToString();
  ExpectValid(closed->mesh);
  EXPECT_EQ(closed->report.criterion, 1);
  EXPECT_LT(closed->report.plane_normal[2], -0.999);  // added: the cover below, in the model
  EXPECT_DOUBLE_EQ(closed->report.offset, 0.25);
  const double expected = CapVolume(a, h) + std::numbers::pi * a * a * 0.25;
  EXPECT_NEAR(closed->report.volume, expected, 1e-3 * expected);
}

// Material added on what the model lacks (the monument's ramp on the ground): the model under
// only half of the bump, so half of the cover lies outside it. S ∪ G* is one solid, so the seed's
// cover stands; a model wholly apart from the cover would make G* a separate shell: refused.
TEST(RegionClosing, AnAddedCoverMayLeaveTheModelWhereTheAdditionStandsOnWhatItLacks) {
  const double a = 2.0, h = 0.5;
  CloseParams params;
  params.offset = 0.25;
  const auto half = DistanceModel::Build(test::CubeMesh(10, {-10, -5, -10}));
  ASSERT_TRUE(half.ok()) << half.status().ToString();
  const auto closed =
      CloseRegion(CapPatch(a, h, 48, 192, false), RegionSide::kAdded, params, half->get());
  ASSERT_TRUE(closed.ok()) << closed.status().ToString();
  ExpectValid(closed->mesh);
  EXPECT_EQ(closed->report.criterion, 1);
  const double expected = CapVolume(a, h) + std::numbers::pi * a * a * 0.25;
  EXPECT_NEAR(closed->report.volume, expected, 1e-3 * expected);

  const auto apart = DistanceModel::Build(test::CubeMesh(10, {5, -5, -10}));
  ASSERT_TRUE(apart.ok()) << apart.status().ToString();
  EXPECT_FALSE(
      CloseRegion(CapPatch(a, h, 48, 192, false), RegionSide::kAdded, params, apart->get()).ok());
}

// A border that rises and falls 0.6 m along two sides: RMS about 0.3 m from its plane.
TEST(RegionClosing, WavyBorderTakesCriterionTwo) {
  const auto f = [](double x, double y) {
    const double rho2 = (x - 2) * (x - 2) + (y - 2) * (y - 2);
    const double dent = rho2 < 2.25 ? 0.5 * std::pow(1 - rho2 / 2.25, 2) : 0.0;
    return 0.6 * std::sin(std::numbers::pi * x / 2) - dent;
  };
  CloseParams params;
  params.offset = 1.5;
  const auto closed =
      CloseRegion(testing::HeightFieldPatch(4, 40, f), RegionSide::kRemoved, params);
  ASSERT_TRUE(closed.ok()) << closed.status().ToString();
  ExpectValid(closed->mesh);
  EXPECT_EQ(closed->report.criterion, 2);
  EXPECT_GT(closed->report.plane_rms, 0.2);
  EXPECT_EQ(closed->report.boundary_vertices, 160u);
  // The cover is the border's copy moved by d along P's normal: each of its vertices, moved back,
  // is a vertex of the patch's border (x or y at 0 or 4).
  const TriangleMesh& g = closed->mesh;
  const Vec3& n = closed->report.plane_normal;
  for (std::size_t i = g.vertices.size() - 160; i < g.vertices.size(); ++i) {
    const Vec3 back = {g.vertices[i][0] - 1.5 * n[0], g.vertices[i][1] - 1.5 * n[1],
                       g.vertices[i][2] - 1.5 * n[2]};
    const bool on_border = std::min({std::abs(back[0]), std::abs(back[0] - 4), std::abs(back[1]),
                                     std::abs(back[1] - 4)}) < 1e-9;
    EXPECT_TRUE(on_border) << i;
    EXPECT_NEAR(back[2], f(back[0], back[1]), 1e-9) << i;
  }
  // Smaller than the box from the dent's bottom to the cover's top, larger than the slab.
  EXPECT_GT(closed->report.volume, 16 * 0.9 * 0.5);
  EXPECT_LT(closed->report.volume, 16 * (0.6 + 1.5 + 0.5));
  // A wider ε makes the same border planar enough: criterion 1.
  params.epsilon = 0.5;
  const auto planar =
      CloseRegion(testing::HeightFieldPatch(4, 40, f), RegionSide::kRemoved, params);
  ASSERT_TRUE(planar.ok()) << planar.status().ToString();
  EXPECT_EQ(planar->report.criterion, 1);
  ExpectValid(planar->mesh);
}

// The fan of the 6 triangles around a vertex of ring 20 removed: a gap of 6 edges.
TEST(RegionClosing, SmallHoleIsFilledAndCounted) {
  const int rings = 64, segments = 256;
  TriangleMesh patch = CapPatch(1.0, 0.3, rings, segments);
  const std::uint32_t centre = 1 + 19 * segments + 50;
  std::erase_if(patch.triangles, [centre](const auto& t) {
    return t[0] == centre || t[1] == centre || t[2] == centre;
  });
  const auto closed = CloseRegion(patch, RegionSide::kRemoved);
  ASSERT_TRUE(closed.ok()) << closed.status().ToString();
  const CloseReport& r = closed->report;
  ExpectValid(closed->mesh);
  ASSERT_EQ(r.loops.size(), 2u);
  EXPECT_EQ(r.loops[0].edges, 256u);  // the longest: the boundary
  EXPECT_EQ(r.loops[1].edges, 6u);
  EXPECT_EQ(r.gaps_filled, 1u);
  EXPECT_GE(r.gap_triangles, 4u);
  EXPECT_EQ(r.vertices_merged, 1u);  // the vertex the hole left unused
  const auto intact = CloseRegion(CapPatch(1.0, 0.3, rings, segments), RegionSide::kRemoved);
  ASSERT_TRUE(intact.ok());
  EXPECT_NEAR(r.volume, intact->report.volume, 1e-4 * intact->report.volume);
  // Naming a loop that is not there.
  CloseParams params;
  params.boundary_loop = 2;
  const auto missing = CloseRegion(patch, RegionSide::kRemoved, params);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("boundary loop 2 asked for, the patch has 2 loops"),
            std::string::npos)
      << missing.status().message();
}

// A fin standing on an interior edge makes it non-manifold (a dangling section, Fig 3.3 f).
TEST(RegionClosing, DanglingFinIsCutOffAndCounted) {
  TriangleMesh patch = CapPatch(1.0, 0.3, 32, 128);
  const auto& t = patch.triangles[500];
  const auto top = static_cast<std::uint32_t>(patch.vertices.size());
  const Vec3 u = patch.vertices[t[0]], w = patch.vertices[t[1]];
  patch.vertices.push_back({(u[0] + w[0]) / 2, (u[1] + w[1]) / 2, u[2] + 0.2});
  patch.triangles.push_back({t[0], t[1], top});
  const auto closed = CloseRegion(patch, RegionSide::kRemoved);
  ASSERT_TRUE(closed.ok()) << closed.status().ToString();
  ExpectValid(closed->mesh);
  EXPECT_GE(closed->report.vertices_split, 1u);
  EXPECT_EQ(closed->report.components_dropped, 1u);
  EXPECT_EQ(closed->report.triangles_dropped, 1u);
  const auto intact = CloseRegion(CapPatch(1.0, 0.3, 32, 128), RegionSide::kRemoved);
  ASSERT_TRUE(intact.ok());
  EXPECT_NEAR(closed->report.volume, intact->report.volume, 1e-9 * intact->report.volume);
}

// One triangle with a corner on the border taken out: its corner's fan splits in two, the
// border passes that vertex twice (pinched, as scanned patches often are).
TEST(RegionClosing, PinchedBorderIsSeparatedAndCounted) {
  const auto f = [](double x, double y) {
    const double rho2 = (x - 2) * (x - 2) + (y - 2) * (y - 2);
    return rho2 < 2.25 ? -0.5 * std::pow(1 - rho2 / 2.25, 2) : 0.0;
  };
  TriangleMesh patch = testing::HeightFieldPatch(4, 16, f);
  patch.triangles.erase(patch.triangles.begin() + 2 * (8 * 16 + 0));  // cell (0, 8), corner (0, 2)
  const auto closed = CloseRegion(patch, RegionSide::kRemoved);
  ASSERT_TRUE(closed.ok()) << closed.status().ToString();
  ExpectValid(closed->mesh);
  EXPECT_EQ(closed->report.pinches_separated, 1u);
  EXPECT_EQ(closed->report.vertices_split, 1u);
  EXPECT_EQ(closed->report.components_dropped, 0u);
  ASSERT_EQ(closed->report.loops.size(), 1u);
  EXPECT_EQ(closed->report.boundary_vertices, 64u + 3u);
}

void ExpectRefused(const TriangleMesh& patch, RegionSide side, const std::string& words) {
  const auto closed = CloseRegion(patch, side);
  ASSERT_FALSE(closed.ok());
  EXPECT_EQ(closed.status().code(), StatusCode::kBadInput);
  EXPECT_NE(closed.status().message().find(words), std::string::npos) << closed.status().message();
}

TEST(RegionClosing, DegenerateClosedAndWronglySidedPatchesAreClearErrors) {
  ExpectRefused({}, RegionSide::kRemoved, "the patch has no triangles");
  TriangleMesh one;
  one.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  one.triangles = {{0, 1, 2}};
  ExpectRefused(one, RegionSide::kRemoved, "all its 3 vertices lie on its boundary");
  TriangleMesh line;
  line.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  line.triangles = {{0, 1, 2}, {0, 0, 1}};
  ExpectRefused(line, RegionSide::kRemoved, "none of its 2 triangles has an area");
  ExpectRefused(test::CubeMesh(), RegionSide::kRemoved, "has no border");
  // A dent is material removed: called added, its cover would cut through it.
  ExpectRefused(CapPatch(1.0, 0.3, 16, 64), RegionSide::kAdded, "the cover would lie on the");
  TriangleMesh bad = one;
  bad.triangles = {{0, 1, 7}};
  ExpectRefused(bad, RegionSide::kRemoved, "patch triangle 0 names vertex 7 of 3");
}

}  // namespace
}  // namespace asbuilt
