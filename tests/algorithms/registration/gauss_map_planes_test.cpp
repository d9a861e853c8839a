// Gauss-map plane clustering (seed 001 §4.3.1): the planes of a meshed box, the k_T threshold, the
// N_r discard, one plane seen in pieces merged, and over a scan's lattice within a small memory
// budget as within a large one.
#include "algorithms/registration/gauss_map_planes.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "algorithms/normals.hpp"
#include "engine/visit/visitor_job.hpp"
#include "tests/algorithms/registration/plane_meshes.hpp"
#include "tests/support/analytic_scan.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::AddGrid;
using testing::PlaneMesh;

double AngleDegrees(const Vec3& a, const Vec3& b) {
  const double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  return std::acos(std::clamp(d, -1.0, 1.0)) * 180 / M_PI;
}

// The plane of `planes` nearest to normal·p + offset = 0, or nullptr.
const SupportedPlane* Find(const std::vector<SupportedPlane>& planes, const Vec3& normal,
                           double offset) {
  for (const SupportedPlane& p : planes)
    if (AngleDegrees(p.normal, normal) < 1 && std::abs(p.offset - offset) < 0.01) return &p;
  return nullptr;
}

TEST(GaussMapPlanes, FindsTheSixFacesOfAMeshedBoxFacingOut) {
  const PlaneMesh box = testing::BoxMesh(2.0, 1.5, 1.0, 0.05);
  const auto found = FindMeshPlanes(box.vertices, box.triangles, GaussMapOptions{});
  ASSERT_TRUE(found.ok()) << found.status().ToString();
  ASSERT_EQ(found->planes.size(), 6u);
  ASSERT_EQ(found->supports.size(), 6u);
  const struct {
    Vec3 normal;
    double offset;
  } faces[] = {{{1, 0, 0}, -2.0}, {{-1, 0, 0}, 0},   {{0, 1, 0}, -1.5},
               {{0, -1, 0}, 0},   {{0, 0, 1}, -1.0}, {{0, 0, -1}, 0}};
  for (const auto& f : faces) {
    const SupportedPlane* p = Find(found->planes, f.normal, f.offset);
    ASSERT_NE(p, nullptr) << f.normal[0] << " " << f.normal[1] << " " << f.normal[2];
    EXPECT_LT(AngleDegrees(p->normal, f.normal), 1e-6);
    EXPECT_NEAR(p->offset, f.offset, 1e-9);
    EXPECT_LT(p->rms, 1e-9);
    EXPECT_GT(p->mean_confidence, 0.99);
    EXPECT_GE(p->points, 100u);
  }
  EXPECT_GT(found->below_k_t, 0u);  // vertices near the edges see two faces
  EXPECT_EQ(found->merged, 0u);
}

// A flat 2 × 2 m grid at 5 cm whose half x > 1 is rough (±5 cm heights).
PlaneMesh HalfRoughGrid(std::uint64_t* rough) {
  PlaneMesh mesh;
  AddGrid(mesh, {0, 0, 0}, {2, 0, 0}, {0, 2, 0}, 40, 40);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> height(-0.05, 0.05);
  *rough = 0;
  for (Vec3& v : mesh.vertices)
    if (v[0] > 1.0 + 1e-9) {
      v[2] = height(rng);
      ++*rough;
    }
  return mesh;
}

TEST(GaussMapPlanes, PointsUnderKtAreLeftOut) {
  std::uint64_t rough = 0;
  const PlaneMesh mesh = HalfRoughGrid(&rough);
  GaussMapOptions options;
  const auto strict = FindMeshPlanes(mesh.vertices, mesh.triangles, options);
  ASSERT_TRUE(strict.ok());
  EXPECT_EQ(strict->points, mesh.vertices.size());
  EXPECT_GT(strict->below_k_t, rough * 8 / 10);
  ASSERT_GE(strict->planes.size(), 1u);
  const SupportedPlane& flat = strict->planes[0];
  EXPECT_LT(AngleDegrees(flat.normal, {0, 0, 1}), 0.01);      // a rough point joins here and there
  EXPECT_GE(flat.points, mesh.vertices.size() - rough - 41);  // the flat half, its border aside
  EXPECT_LE(flat.points, mesh.vertices.size() - rough + rough / 20);
  options.k_t = 0;  // every point may join: nothing is left out
  const auto all = FindMeshPlanes(mesh.vertices, mesh.triangles, options);
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->below_k_t, 0u);
}

TEST(GaussMapPlanes, ClustersUnderNrAreDiscarded) {
  PlaneMesh mesh;
  AddGrid(mesh, {0, 0, 0}, {1.5, 0, 0}, {0, 1.5, 0}, 30, 30);  // 961 vertices
  AddGrid(mesh, {5, 0, 1}, {0.3, 0, 0.3}, {0, 0.3, 0}, 6, 6);  // 49, tilted 45°
  GaussMapOptions options;
  const auto kept = FindMeshPlanes(mesh.vertices, mesh.triangles, options);
  ASSERT_TRUE(kept.ok());
  ASSERT_EQ(kept->planes.size(), 1u);
  EXPECT_EQ(kept->planes[0].points, 961u);
  EXPECT_EQ(kept->discarded_clusters, 1u);
  EXPECT_EQ(kept->discarded_points, 49u);
  options.n_r = 40;
  const auto both = FindMeshPlanes(mesh.vertices, mesh.triangles, options);
  ASSERT_TRUE(both.ok());
  ASSERT_EQ(both->planes.size(), 2u);
  EXPECT_EQ(both->planes[1].points, 49u);
  EXPECT_LT(AngleDegrees(both->planes[1].normal, {-M_SQRT1_2, 0, M_SQRT1_2}), 1e-6);
  EXPECT_EQ(both->discarded_clusters, 0u);
}

TEST(GaussMapPlanes, OnePlaneSeenInTwoPiecesIsOnePlane) {
  PlaneMesh mesh;
  AddGrid(mesh, {0, 0, 0}, {1, 0, 0}, {0, 1, 0}, 20, 20);        // z = 0
  AddGrid(mesh, {1.5, 0, 0.004}, {1, 0, 0}, {0, 1, 0}, 20, 20);  // z = 4 mm: the same wall
  AddGrid(mesh, {3, 0, 0.3}, {1, 0, 0}, {0, 1, 0}, 20, 20);      // a parallel plane 0.3 m up
  const auto found = FindMeshPlanes(mesh.vertices, mesh.triangles, GaussMapOptions{});
  ASSERT_TRUE(found.ok());
  ASSERT_EQ(found->planes.size(), 2u);
  EXPECT_EQ(found->clusters, 3u);
  EXPECT_EQ(found->merged, 1u);
  EXPECT_EQ(found->planes[0].points, 2u * 441);
  EXPECT_NEAR(found->planes[0].centroid[2], 0.002, 1e-9);
  EXPECT_LT(AngleDegrees(found->planes[0].normal, {0, 0, 1}), 0.3);  // the 4 mm step tilts it
  EXPECT_NEAR(found->planes[0].bbox[0], 0, 1e-12);
  EXPECT_NEAR(found->planes[0].bbox[3], 2.5, 1e-12);
  EXPECT_NEAR(found->planes[1].offset, -0.3, 1e-9);
  // The two pieces' support is both pieces'.
  EXPECT_GT(found->supports[0].voxels.size(), found->supports[1].voxels.size() * 9 / 5);
}

TEST(GaussMapPlanes, RefusesParametersOutOfRange) {
  const PlaneMesh box = testing::BoxMesh(1, 1, 1, 0.1);
  GaussMapOptions options;
  options.p_t_degrees = 0;
  EXPECT_EQ(FindMeshPlanes(box.vertices, box.triangles, options).status().code(),
            StatusCode::kInvalidArgument);
  options = {};
  options.k_t = 1.5;
  EXPECT_EQ(FindMeshPlanes(box.vertices, box.triangles, options).status().code(),
            StatusCode::kInvalidArgument);
  const std::vector<std::array<std::uint32_t, 3>> bad = {{0, 1, 100000}};
  const auto status = FindMeshPlanes(box.vertices, bad, GaussMapOptions{}).status();
  EXPECT_EQ(status.code(), StatusCode::kInvalidArgument);
  EXPECT_NE(status.message().find("vertex 100000"), std::string::npos);
}

// The analytic scan (tests/support/analytic_scan.hpp: floor z = −1.5, a cylinder wall, a pipe),
// tile 32, with its normals.
class ScanPlanes : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    testing::AnalyticScanSpec spec;
    spec.columns = 720;
    spec.rows = 240;
    testing::IngestAnalyticScan(dir_->Sub("s.ptx"), dir_->Sub("a"), spec,
                                testing::MakeAnalyticScan(spec), 32);
    NormalsVisitor normals(5);
    VisitorJobOptions job;
    job.archive = dir_->Sub("a");
    job.progress = ProgressMode::kNone;
    ASSERT_TRUE(RunVisitorJob(job, {&normals}, nullptr).ok());
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static Result<GaussMapPlanes> Run(const GaussMapOptions& options, std::uint64_t memory) {
    StoreOptions read;
    read.read_only = true;
    auto store = OpenArchive(dir_->Sub("a"), read).value();
    const ScanInfo scan = ReadScans(*store).value().at(0);
    return FindScanPlanes(*store, scan, options, memory);
  }
  static testing::TempDir* dir_;
};
testing::TempDir* ScanPlanes::dir_ = nullptr;

TEST_F(ScanPlanes, FindTheFloorFacingTheScannerInAnyMemoryBudget) {
  const auto large = Run(GaussMapOptions{}, 1ull << 30);
  ASSERT_TRUE(large.ok()) << large.status().ToString();
  ASSERT_FALSE(large->planes.empty());
  const SupportedPlane& floor = large->planes[0];  // the largest
  EXPECT_LT(AngleDegrees(floor.normal, {0, 0, 1}), 0.1);
  EXPECT_NEAR(floor.offset, 1.5, 0.002);
  EXPECT_LT(floor.rms, 0.002);
  for (const SupportedPlane& p : large->planes)
    EXPECT_GT(p.offset, 0);  // facing the scanner
  // Only the floor is a plane: the wall and the pipe are curved, their facets small or many.
  EXPECT_GT(floor.points, large->points / 4);
  // A budget of a few tiles: the label maps packed, tiles read again; the same planes.
  const auto small = Run(GaussMapOptions{}, 4u << 20);
  ASSERT_TRUE(small.ok()) << small.status().ToString();
  ASSERT_EQ(small->planes.size(), large->planes.size());
  EXPECT_GE(small->tiles_read, large->tiles_read);
  for (std::size_t i = 0; i < large->planes.size(); ++i) {
    EXPECT_EQ(small->planes[i].points, large->planes[i].points);
    EXPECT_NEAR(small->planes[i].offset, large->planes[i].offset, 1e-9);
  }
}

TEST_F(ScanPlanes, KtAndNrLeaveOutAndDiscard) {
  GaussMapOptions options;
  options.k_t = 1;  // no measured window is exactly flat
  const auto none = Run(options, 1ull << 30);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none->planes.empty());
  EXPECT_EQ(none->below_k_t, none->points);
  options = {};
  options.n_r = 1'000'000'000;
  const auto discarded = Run(options, 1ull << 30);
  ASSERT_TRUE(discarded.ok());
  EXPECT_TRUE(discarded->planes.empty());
  EXPECT_GT(discarded->discarded_clusters, 0u);
  EXPECT_EQ(discarded->clusters, 0u);
  EXPECT_EQ(discarded->discarded_points + discarded->below_k_t <= discarded->points, true);
  EXPECT_GT(discarded->discarded_points, discarded->points / 2);
}

}  // namespace
}  // namespace asbuilt
