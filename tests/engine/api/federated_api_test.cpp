// The query server over an unmerged archive (issue 24): the shards of a distributed ingest, with
// layers a job over the shards wrote, served beside a copy of it merged — every read answers as
// the merged archive's does, and writes of layers are refused naming `merge`.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>

#include "engine/api/client.hpp"
#include "engine/archive/archive_merge.hpp"
#include "engine/archive/sharded_job.hpp"
#include "engine/ingest/sharded_ingest.hpp"
#include "engine/visit/visitor_job.hpp"
#include "tests/engine/api/api_fixture.hpp"
#include "tests/engine/api/test_visitor.hpp"
#include "tests/support/ptx_fixture.hpp"

namespace asbuilt {
namespace {

using testing::ServerProcess;
using testing::TempDir;

[[noreturn]] void Die(const std::string& what) {
  std::fprintf(stderr, "federated test archive: %s\n", what.c_str());
  std::abort();
}

// Five one-scan files (the third coloured and posed) ingested into 3 shards, then the test
// visitors run over the shards as one job (sharded_job.hpp), as `asbuilt normals` does there.
void BuildShardedArchive(const TempDir& dir, const std::string& archive) {
  IngestOptions options;
  options.archive = archive;
  options.tile_size = 16;
  options.threads = 1;
  options.progress = ProgressMode::kNone;
  std::vector<std::uint64_t> sizes, counts;
  for (std::uint32_t i = 0; i < 5; ++i) {
    testing::PtxScanSpec spec{.columns = 48 + 8 * i, .rows = 32, .seed = 21 + i};
    if (i == 2) {
      spec.colour = true;
      spec.pose = {0, -1, 0, 3.5, 1, 0, 0, -1.0, 0, 0, 1, 0.5, 0, 0, 0, 1};
    }
    options.files.push_back(dir.Sub("f" + std::to_string(i) + ".ptx"));
    testing::WritePtxFile(options.files.back(), {spec});
    sizes.push_back(std::filesystem::file_size(options.files.back()));
    counts.push_back(1);
  }
  auto start = PrepareShardedIngest(options, 3);
  if (!start.ok()) Die(start.status().ToString());
  const ShardCatalogue plan =
      PlanPartitions(options.files, AssignShards(sizes, 3), counts, 3, start->first_scan_id);
  if (!WriteCatalogue(archive, plan).ok()) Die("catalogue");
  for (std::uint32_t k = 0; k < 3; ++k)
    if (auto report = IngestShard(options, plan, k, nullptr); !report.ok())
      Die(report.status().ToString());
  auto copy = MakeVisitor(testing::TestVisitors(), "copy_intensity", {});
  auto mesh = MakeVisitor(testing::TestVisitors(), "quad_mesh", {});
  if (!copy.ok() || !mesh.ok()) Die("the test visitors do not build");
  auto job = PlanShardedJob(
      archive, "", {{"intensity_copy", LayerKind::kValues}, {"mesh", LayerKind::kMesh}}, 1);
  if (!job.ok()) Die(job.status().ToString());
  const Status ran = RunWorkerStores(*job, 0, [&](TileStore& store, const JobStore&) -> Status {
    VisitorJobOptions visit;
    visit.progress = ProgressMode::kNone;
    return RunVisitorJob(store, visit, {copy->get(), mesh->get()}, nullptr, nullptr).status();
  });
  if (!ran.ok()) Die(ran.ToString());
}

class ApiFederated : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    const std::string sharded = dir_->Sub("sharded"), merged = dir_->Sub("merged");
    BuildShardedArchive(*dir_, sharded);
    std::filesystem::copy(sharded, merged, std::filesystem::copy_options::recursive);
    if (auto report = MergeShards(merged); !report.ok()) Die(report.status().ToString());
    sharded_ =
        testing::StartTestServer(sharded, {"--writable"}, dir_->Sub("sharded.err")).release();
    merged_ = testing::StartTestServer(merged, {}, dir_->Sub("merged.err")).release();
  }
  static void TearDownTestSuite() {
    for (ServerProcess* server : {sharded_, merged_}) {
      if (server) {
        EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
      }
      delete server;
    }
    delete dir_;
  }

  static inline TempDir* dir_ = nullptr;
  static inline ServerProcess* sharded_ = nullptr;
  static inline ServerProcess* merged_ = nullptr;
};

void ExpectSameScans(const std::vector<client::ScanInfo>& a,
                     const std::vector<client::ScanInfo>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].columns, b[i].columns);
    EXPECT_EQ(a[i].points, b[i].points);
    EXPECT_EQ(a[i].pose, b[i].pose);
    EXPECT_EQ(a[i].bbox_world.min, b[i].bbox_world.min);
    EXPECT_EQ(a[i].bbox_world.max, b[i].bbox_world.max);
  }
}

void ExpectSameLayers(const std::vector<client::LayerInfo>& a,
                      const std::vector<client::LayerInfo>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].id, b[i].id);
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].kind, b[i].kind);
  }
}

void ExpectSamePoints(const client::PointSet& a, const client::PointSet& b) {
  EXPECT_EQ(a.truncated, b.truncated);
  EXPECT_EQ(a.tiles_read, b.tiles_read);
  ASSERT_EQ(a.scans.size(), b.scans.size());
  for (std::size_t i = 0; i < a.scans.size(); ++i) {
    EXPECT_EQ(a.scans[i].scan, b.scans[i].scan);
    EXPECT_EQ(a.scans[i].x, b.scans[i].x);
    EXPECT_EQ(a.scans[i].y, b.scans[i].y);
    EXPECT_EQ(a.scans[i].z, b.scans[i].z);
    EXPECT_EQ(a.scans[i].intensity, b.scans[i].intensity);
    EXPECT_EQ(a.scans[i].rgb, b.scans[i].rgb);
  }
}

// The acceptance: the federated archive serves info, box queries and images across
// shards — each answer the merged archive's.
TEST_F(ApiFederated, ServesInfoBoxQueriesAndImagesAcrossShardsAsTheMergedArchive) {
  client::Client sharded(sharded_->address()), merged(merged_->address());
  const client::ArchiveSummary a = sharded.Info(), b = merged.Info();
  ASSERT_EQ(a.scans.size(), 5u);
  ExpectSameScans(a.scans, b.scans);
  ExpectSameLayers(a.layers, b.layers);
  ASSERT_EQ(a.usage.size(), b.usage.size());
  for (std::size_t i = 0; i < a.usage.size(); ++i) {
    EXPECT_EQ(a.usage[i].scan, b.usage[i].scan);
    EXPECT_EQ(a.usage[i].name, b.usage[i].name);
    EXPECT_EQ(a.usage[i].tiles, b.usage[i].tiles);
    EXPECT_EQ(a.usage[i].bytes, b.usage[i].bytes);
  }
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.tile_bytes, b.tile_bytes);
  const client::ScanList listed = sharded.Scans(), listed_merged = merged.Scans();
  ExpectSameScans(listed.scans, listed_merged.scans);
  ExpectSameLayers(listed.layers, listed_merged.layers);

  // Box queries over every scan: the step and the limit count across the shards as across the
  // merged archive's scans (a limit that stops in the middle of them).
  client::PointQuery box;
  box.box = {{-1e3, -1e3, -1e3}, {1e3, 1e3, 1e3}};
  const client::PointSet all = merged.Points(box);
  ASSERT_EQ(all.scans.size(), 5u);
  ExpectSamePoints(sharded.Points(box), all);
  box.step = 7;
  box.limit = a.points / 7 / 2;
  const client::PointSet cut = merged.Points(box);
  EXPECT_TRUE(cut.truncated);
  EXPECT_GT(cut.scans.size(), 1u);
  ExpectSamePoints(sharded.Points(box), cut);
  box.box = {{-2, -2, -1}, {2, 2, 1}};
  box.scans = {"f3-0", "1", "f2-0"};
  box.step = 3;
  box.limit = 1000000;
  ExpectSamePoints(sharded.Points(box), merged.Points(box));

  for (const client::ScanInfo& scan : a.scans) {
    for (const client::ImageKind kind :
         {client::ImageKind::kReflectance, client::ImageKind::kRange}) {
      client::ImageQuery image;
      image.scan = scan.name;
      image.kind = kind;
      const client::Image one = sharded.RenderImage(image), other = merged.RenderImage(image);
      EXPECT_FALSE(one.png.empty());
      EXPECT_EQ(one.png, other.png) << "scan " << scan.name;
    }
  }
}

TEST_F(ApiFederated, TilesMeshesViewsPicksAndReadingJobsAreTheMergedArchives) {
  client::Client sharded(sharded_->address()), merged(merged_->address());
  for (const client::ScanInfo& scan : merged.Scans().scans) {
    const std::string id = std::to_string(scan.id);
    for (const std::string layer : {"points", "intensity_copy", "mesh"}) {
      client::TileQuery query;
      query.scan = id;
      query.layer = layer;
      query.form = client::TileForm::kRaw;
      std::vector<std::vector<std::uint8_t>> one, other;
      const client::TileSummary s1 =
          sharded.Tiles(query, [&](client::Tile&& t) { one.push_back(std::move(t.raw)); });
      const client::TileSummary s2 =
          merged.Tiles(query, [&](client::Tile&& t) { other.push_back(std::move(t.raw)); });
      EXPECT_GT(s1.tiles, 0u);
      EXPECT_EQ(s1.layer, s2.layer);
      EXPECT_EQ(one, other) << "scan " << id << " layer " << layer;
    }
    client::MeshQuery mesh;
    mesh.scan = id;
    mesh.world = true;
    const client::Mesh m1 = sharded.MeshRegion(mesh), m2 = merged.MeshRegion(mesh);
    EXPECT_FALSE(m1.triangles.empty());
    EXPECT_EQ(m1.vertices, m2.vertices);
    EXPECT_EQ(m1.triangles, m2.triangles);
    client::ViewQuery view;
    view.scan = id;
    view.yaw_deg = 30;
    view.fov_deg = 70;
    view.width = 64;
    view.height = 48;
    view.pick_map = true;
    const client::View v1 = sharded.RenderView(view), v2 = merged.RenderView(view);
    EXPECT_EQ(v1.png, v2.png);
    EXPECT_EQ(v1.pick_map, v2.pick_map);
    client::PickQuery pick;
    pick.scan = id;
    pick.azimuth_deg = 10;
    pick.zenith_deg = 80;
    const client::PickResult p1 = sharded.Pick(pick), p2 = merged.Pick(pick);
    EXPECT_EQ(p1.found, p2.found);
    EXPECT_EQ(p1.world, p2.world);
    EXPECT_EQ(p1.cell_column, p2.cell_column);
    // A job that only reads runs on the store holding its scan.
    client::JobQuery count;
    count.job = "count_tiles";
    count.scan = id;
    EXPECT_EQ(sharded.RunJob(count, nullptr).json, merged.RunJob(count, nullptr).json);
  }
}

// The poses' history lives in the base, the scans in the shards: a scan's history is answered
// as over the merged archive, and a scan no store holds is still not found.
TEST_F(ApiFederated, PoseHistoryOfAScanInAShardIsTheMergedArchives) {
  client::Client sharded(sharded_->address()), merged(merged_->address());
  for (const client::ScanInfo& scan : merged.Scans().scans)
    EXPECT_EQ(sharded.PoseHistory(scan.id), merged.PoseHistory(scan.id)) << "scan " << scan.id;
  try {
    sharded.PoseHistory(987654);
    ADD_FAILURE() << "a scan the archive lacks was answered";
  } catch (const client::Error& e) {
    EXPECT_EQ(e.code(), client::ErrorCode::kNotFound) << e.what();
  }
}

TEST_F(ApiFederated, WritingLayersIsRefusedNamingMerge) {
  client::Client sharded(sharded_->address());
  const auto expect_refused = [](const auto& call) {
    try {
      call();
      ADD_FAILURE() << "a write into a sharded archive was accepted";
    } catch (const client::Error& e) {
      EXPECT_EQ(e.code(), client::ErrorCode::kUnsupported) << e.what();
      EXPECT_NE(std::string(e.what()).find("asbuilt merge"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("3 unmerged shard"), std::string::npos) << e.what();
    }
  };
  client::VisitorQuery visit;
  visit.visitor = "copy_intensity";
  visit.scan = "0";
  expect_refused([&] { sharded.RunVisitor(visit, "", nullptr); });
  client::JobQuery job;
  job.job = "copy_layer";
  job.scan = "0";
  expect_refused([&] { sharded.RunJobAsWriter(job, "", nullptr); });
  // A job that reads needs a scan to find its store.
  client::JobQuery every;
  every.job = "count_tiles";
  try {
    sharded.RunJob(every, nullptr);
    ADD_FAILURE() << "a job over every scan of the shards ran on one store";
  } catch (const client::Error& e) {
    EXPECT_EQ(e.code(), client::ErrorCode::kUnsupported) << e.what();
    EXPECT_NE(std::string(e.what()).find("name a scan"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace asbuilt
