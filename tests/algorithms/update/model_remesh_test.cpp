// RemeshModel (seed 001 §4.4): a box remeshed to a finer edge stays closed and valid with its
// volume to round-off (its 12 sharp edges kept, its 8 corners fixed), a box limits the remeshing
// to the triangles near it, a UV sphere comes out at the target edge, and bad input is refused.
#include "algorithms/update/model_remesh.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "algorithms/update/mesh_validity.hpp"
#include "tests/algorithms/update/analytic_meshes.hpp"
#include "tests/algorithms/update/test_meshes.hpp"

namespace asbuilt {
namespace {

void ExpectValid(const TriangleMesh& mesh) {
  const auto report = CheckMeshValidity(mesh);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_TRUE(report->Valid()) << report->Summary();
}

TEST(ModelRemesh, BoxKeepsItsEdgesCornersAndVolume) {
  const TriangleMesh box = testing::BoxMesh({0, 0, 0}, {2, 1, 0.5});
  RemeshParams params;
  params.target_edge = 0.1;
  const auto remeshed = RemeshModel(box, params);
  ASSERT_TRUE(remeshed.ok()) << remeshed.status().ToString();
  const RemeshReport& r = remeshed->report;
  ExpectValid(remeshed->mesh);
  EXPECT_EQ(r.feature_edges, 12u);
  EXPECT_EQ(r.fixed_corners, 8u);
  EXPECT_EQ(r.triangles_selected, 12u);
  EXPECT_GT(r.triangles_out, 1000u);
  EXPECT_NEAR(r.mean_edge_out, 0.1, 0.03);
  EXPECT_NEAR(r.volume_out, 1.0, 1e-9);
  EXPECT_NEAR(r.volume_in, 1.0, 1e-15);
  // Every vertex stays on the box's surface.
  for (const Vec3& v : remeshed->mesh.vertices) {
    double nearest = 1e9;
    for (int a = 0; a < 3; ++a) {
      const double hi = a == 0 ? 2 : a == 1 ? 1 : 0.5;
      nearest = std::min({nearest, std::abs(v[a]), std::abs(v[a] - hi)});
    }
    EXPECT_LT(nearest, 1e-12);
  }
}

TEST(ModelRemesh, BoxOptionRemeshesOnlyNearIt) {
  RemeshParams coarse;
  coarse.target_edge = 0.4;
  const auto base = RemeshModel(testing::BoxMesh({0, 0, 0}, {4, 4, 2}), coarse);
  ASSERT_TRUE(base.ok()) << base.status().ToString();
  RemeshParams fine;
  fine.target_edge = 0.05;
  fine.box = MeshBox{{3, 3, 1}, {4.1, 4.1, 2.1}};
  const auto local = RemeshModel(base->mesh, fine);
  ASSERT_TRUE(local.ok()) << local.status().ToString();
  ExpectValid(local->mesh);
  EXPECT_LT(local->report.triangles_selected, base->mesh.triangles.size() / 4);
  EXPECT_NEAR(local->report.volume_out, 32.0, 32e-9);
  // The far corner's triangles are the coarse ones, as they were.
  std::size_t far_small = 0, near_small = 0;
  for (const auto& t : local->mesh.triangles) {
    const Vec3& a = local->mesh.vertices[t[0]];
    const Vec3& b = local->mesh.vertices[t[1]];
    const double edge = std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    const bool near = a[0] > 3.2 && a[1] > 3.2 && a[2] > 1.2;
    const bool far = a[0] < 2 && a[1] < 2;
    if (edge < 0.1 && far) ++far_small;
    if (edge < 0.1 && near) ++near_small;
  }
  EXPECT_EQ(far_small, 0u);
  EXPECT_GT(near_small, 500u);
}

// A box of 20 m whose faces are two triangles each, remeshed at 0.1 m near one corner only: the
// triangles meeting the 2 m box are first cut to 0.5 m, so the fine pass stays near the corner.
TEST(ModelRemesh, BoxMuchSmallerThanTheModelsTrianglesStaysLocal) {
  RemeshParams params;
  params.target_edge = 0.1;
  params.box = MeshBox{{-0.1, -0.1, -0.1}, {2, 2, 2}};
  const auto local = RemeshModel(testing::BoxMesh({0, 0, 0}, {20, 20, 10}), params);
  ASSERT_TRUE(local.ok()) << local.status().ToString();
  ExpectValid(local->mesh);
  EXPECT_DOUBLE_EQ(local->report.coarse_edge, 0.525);
  EXPECT_NEAR(local->report.volume_out, 4000, 4000e-12);
  // The corner's three 2.1 m squares at 0.1 m are about 3 000 triangles (the whole surface at
  // 0.1 m would be about 370 000), the 0.5 m ring around them a few hundred more.
  EXPECT_LT(local->report.triangles_out, 20000u);
  EXPECT_GT(local->report.triangles_out, 2000u);
}

TEST(ModelRemesh, SphereComesOutAtTheTargetEdge) {
  const TriangleMesh sphere = test::SphereMesh(1.0, 16, 32);
  RemeshParams params;
  params.target_edge = 0.05;
  const auto remeshed = RemeshModel(sphere, params);
  ASSERT_TRUE(remeshed.ok()) << remeshed.status().ToString();
  ExpectValid(remeshed->mesh);
  EXPECT_NEAR(remeshed->report.mean_edge_out, 0.05, 0.015);
  EXPECT_NEAR(MeanEdgeLength(remeshed->mesh), remeshed->report.mean_edge_out, 1e-15);
  // Projected onto the input's facets: the volume within the facets' own sag of the input's.
  EXPECT_NEAR(remeshed->report.volume_out, remeshed->report.volume_in,
              0.01 * remeshed->report.volume_in);
}

TEST(ModelRemesh, BadInputIsRefused) {
  TriangleMesh open = testing::BoxMesh({0, 0, 0}, {1, 1, 1});
  open.triangles.pop_back();
  RemeshParams params;
  params.target_edge = 0.1;
  const auto refused = RemeshModel(open, params);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), StatusCode::kBadInput);
  EXPECT_NE(refused.status().message().find("gaps"), std::string::npos);
  params.target_edge = 0;
  EXPECT_EQ(RemeshModel(testing::BoxMesh({0, 0, 0}, {1, 1, 1}), params).status().code(),
            StatusCode::kInvalidArgument);
  params.target_edge = 0.1;
  params.box = MeshBox{{5, 5, 5}, {6, 6, 6}};
  EXPECT_EQ(RemeshModel(testing::BoxMesh({0, 0, 0}, {1, 1, 1}), params).status().code(),
            StatusCode::kInvalidArgument);
}

TEST(ModelRemesh, MeanEdgeLengthCountsEachEdgeOnce) {
  // The unit cube: 12 edges of 1 and 6 face diagonals of √2.
  EXPECT_NEAR(MeanEdgeLength(testing::BoxMesh({0, 0, 0}, {1, 1, 1})), (12 + 6 * std::sqrt(2)) / 18,
              1e-15);
  EXPECT_EQ(MeanEdgeLength({}), 0);
}

}  // namespace
}  // namespace asbuilt
