// The distance layer over an archive: a posed synthetic scan meshed by the `mesh` visitor, its
// vertices' distances to a model in the world frame, NaN elsewhere, and resume after an
// interruption.
#include "algorithms/update/distance_layer.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "algorithms/grid_mesh.hpp"
#include "engine/mesh/mesh_export.hpp"
#include "engine/mesh/mesh_view.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "engine/visit/visitor_job.hpp"
#include "tests/algorithms/update/analytic_meshes.hpp"
#include "tests/support/scan_archive.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

std::array<double, 3> World(const ScanInfo& scan, const std::array<double, 3>& p) {
  const auto& m = scan.pose;
  return {m[0] * p[0] + m[1] * p[1] + m[2] * p[2] + m[3],
          m[4] * p[0] + m[5] * p[1] + m[6] * p[2] + m[7],
          m[8] * p[0] + m[9] * p[1] + m[10] * p[2] + m[11]};
}

struct Fixture {
  testing::TempDir dir;
  std::string archive;
  std::unique_ptr<TileStore> store;
  ScanInfo scan;
  std::unique_ptr<DistanceModel> model;
};

// A 120 × 90 scan in tiles of 32, rotated 90° about z and moved, meshed; the model a box.
void MakeFixture(Fixture& f, bool mesh = true) {
  testing::PtxScanSpec spec;
  spec.columns = 120;
  spec.rows = 90;
  spec.pose = {0, -1, 0, 2, 1, 0, 0, -1, 0, 0, 1, 0.5, 0, 0, 0, 1};
  auto made = testing::MakeScanArchive(f.dir.path().string(), spec, 32);
  ASSERT_TRUE(made.ok()) << made.status().ToString();
  f.archive = made->path;
  made->store.reset();
  if (mesh) {
    GridMeshVisitor visitor{MeshFilterOptions{}};
    VisitorJobOptions job;
    job.archive = f.archive;
    job.progress = ProgressMode::kNone;
    job.memory_bytes = 64u << 20;
    ASSERT_TRUE(RunVisitorJob(job, {&visitor}, nullptr).ok());
  }
  f.store = OpenArchive(f.archive, {}).value();
  f.scan = ReadScans(*f.store).value().at(0);
  f.model = DistanceModel::Build(testing::BoxMesh({-1, -3, -1}, {3, 1, 1.5})).value();
}

// Every point's stored value against the model's distance of its world position; the count of
// values equals the stitched mesh's vertices.
void ExpectLayerMatches(const Fixture& f, std::uint64_t* values_out) {
  auto reader = ScanReader::Open(*f.store, f.scan, {}).value();
  const LayerInfo layer = reader->RequireLayer(kDistanceLayer, LayerKind::kValues).value();
  std::uint64_t values = 0, nans = 0;
  for (std::uint16_t row = 0; row < reader->grid().tile_rows(); ++row)
    for (std::uint16_t col = 0; col < reader->grid().tile_cols(); ++col) {
      const auto points = reader->ReadPoints({row, col}).value();
      if (!points) continue;
      const auto tile =
          reader->ReadValues(layer, {row, col}, static_cast<std::uint32_t>(points->size()));
      ASSERT_TRUE(tile.ok()) << tile.status().ToString();
      const auto& d = std::get<std::vector<float>>(tile->Find(kDistanceChannel)->values);
      for (std::uint32_t i = 0; i < points->size(); ++i) {
        if (std::isnan(d[i])) {
          ++nans;
          continue;
        }
        ++values;
        ASSERT_NEAR(d[i], f.model->Distance(World(f.scan, points->Position(i))), 1e-6);
      }
    }
  auto view = MeshView::Open(*f.store, f.scan).value();
  const auto mesh = CollectMesh(*view, {}, CoordinateFrame::kWorld, UINT64_MAX).value();
  EXPECT_EQ(values, mesh.vertices.size());
  EXPECT_GT(values, 1000u);
  EXPECT_GT(nans, 0u);  // the fixture's no-return neighbours leave some points out of the mesh
  *values_out = values;
}

TEST(DistanceLayer, StoresTheWorldFrameDistanceOfEveryMeshVertex) {
  Fixture f;
  MakeFixture(f);
  DistanceLayerOptions options;
  options.model_parameters = "model=box";
  const auto report = WriteDistanceLayer(*f.store, f.scan, *f.model, options);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  std::uint64_t values = 0;
  ExpectLayerMatches(f, &values);
  EXPECT_EQ(report->stats.count, values);
  EXPECT_EQ(report->stats.count + report->stats.missing, report->points);
  EXPECT_EQ(report->tiles_resumed, 0u);
  EXPECT_EQ(report->tiles, 12u);  // 4 × 3 tiles of 32
}

TEST(DistanceLayer, InterruptedRunResumesToTheSameStatistics) {
  Fixture f;
  MakeFixture(f);
  DistanceLayerOptions options;
  options.model_parameters = "model=box";
  const DistanceStats whole = WriteDistanceLayer(*f.store, f.scan, *f.model, options)->stats;
  options.model_parameters = "model=box again";  // another model: the layer starts over
  std::atomic<bool> cancel{false};
  options.cancel = &cancel;
  options.progress = [&](std::uint64_t done, std::uint64_t) {
    if (done == 5) cancel = true;
  };
  const auto interrupted = WriteDistanceLayer(*f.store, f.scan, *f.model, options);
  EXPECT_EQ(interrupted.status().code(), StatusCode::kCancelled);
  cancel = false;
  options.progress = nullptr;
  const auto resumed = WriteDistanceLayer(*f.store, f.scan, *f.model, options);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  EXPECT_GE(resumed->tiles_resumed, 1u);
  EXPECT_LT(resumed->tiles_resumed, resumed->tiles);
  EXPECT_EQ(resumed->stats.count, whole.count);
  EXPECT_EQ(resumed->stats.histogram, whole.histogram);
  EXPECT_EQ(resumed->stats.percentiles, whole.percentiles);
  EXPECT_NEAR(resumed->stats.mean, whole.mean, 1e-6);
  std::uint64_t values = 0;
  ExpectLayerMatches(f, &values);
}

TEST(DistanceLayer, ScanWithoutMeshIsRefused) {
  Fixture f;
  MakeFixture(f, false);
  const auto report = WriteDistanceLayer(*f.store, f.scan, *f.model, {});
  EXPECT_EQ(report.status().code(), StatusCode::kNotFound) << report.status().ToString();
}

}  // namespace
}  // namespace asbuilt
