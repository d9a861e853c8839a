// The plan of a job over a federated archive's scans (engine/archive/sharded_job.hpp), without an
// engine: shards made by the library half of a distributed ingest in this process.
#include "engine/archive/sharded_job.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "engine/archive/band_fold.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/sharded_archive.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

// Four one-scan files of different sizes ingested into `shards` shards of `archive`.
void ShardedArchive(const TempDir& dir, const std::string& archive, std::uint32_t shards) {
  IngestOptions options;
  options.archive = archive;
  options.tile_size = 16;
  options.threads = 1;
  options.progress = ProgressMode::kNone;
  for (std::uint32_t i = 0; i < 4; ++i) {
    options.files.push_back(dir.Sub("f" + std::to_string(i) + ".ptx"));
    testing::WritePtxFile(options.files.back(), {{.columns = 20 + 10 * i, .rows = 20, .seed = i}});
  }
  const auto plan = testing::IngestShardsInTurn(options, shards);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
}

void PutLayerInto(const std::string& store_dir, const LayerInfo& layer) {
  auto store = std::move(OpenArchive(store_dir, {}).value());
  WriteBatch batch;
  PutLayer(batch, layer);
  ASSERT_TRUE(store->Apply(batch).ok());
}

const std::vector<OutputLayer> kOutputs = {{"normals", LayerKind::kValues},
                                           {"smoothed", LayerKind::kValues}};

TEST(ShardedJob, GivesEachStoreToOneWorkerAndLayerIdsAsTheMergedArchiveWould) {
  TempDir dir;
  const std::string archive = dir.Sub("a");
  ShardedArchive(dir, archive, 2);
  // An earlier job wrote `normals` into shard 1 only, and a layer of id 20 into shard 0.
  PutLayerInto(archive + "/shards/1", {16, "normals", LayerKind::kValues});
  PutLayerInto(archive + "/shards/0", {20, "labels", LayerKind::kValues});
  const auto plan = PlanShardedJob(archive, "", kOutputs, 2);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  ASSERT_EQ(plan->stores.size(), 2u);  // the base holds no scan
  EXPECT_EQ(plan->stores[0].directory, archive + "/shards/0");
  EXPECT_NE(plan->stores[0].worker, plan->stores[1].worker);
  EXPECT_EQ(plan->scans(), 4u);
  ASSERT_EQ(plan->layers.size(), 2u);
  EXPECT_EQ(plan->layers[0].id, 16);  // kept where it exists
  EXPECT_EQ(plan->layers[1].id, 21);  // after the largest id of any store
  const auto decoded = DecodeJobPlan(EncodeJobPlan(*plan));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(EncodeJobPlan(*decoded), EncodeJobPlan(*plan));
  EXPECT_EQ(decoded->stores, plan->stores);
  EXPECT_EQ(DecodeJobPlan("store 0 5 2 7\n").status().code(), StatusCode::kCorruption);
  // One worker takes every store; a chosen scan plans only its store.
  EXPECT_EQ(PlanShardedJob(archive, "", kOutputs, 1)->stores[1].worker, 0u);
  const auto one = PlanShardedJob(archive, "2", kOutputs, 4);
  ASSERT_TRUE(one.ok());
  ASSERT_EQ(one->stores.size(), 1u);
  EXPECT_EQ(one->stores[0].scans, std::vector<std::uint32_t>{2});

  // Each store gets the entries it lacks; one holding a name under another id is refused.
  std::vector<std::string> ran;
  ASSERT_TRUE(
      RunWorkerStores(*plan, plan->stores[0].worker, [&](TileStore& store, const JobStore& which) {
        ran.push_back(which.directory);
        const auto layers = ReadLayers(store.Snapshot().value()).value();
        EXPECT_EQ(std::count_if(layers.begin(), layers.end(),
                                [](const LayerInfo& l) { return l.name == "smoothed"; }),
                  1);
        return Status::Ok();
      }).ok());
  EXPECT_EQ(ran, std::vector<std::string>{plan->stores[0].directory});
  auto shard = std::move(OpenArchive(archive + "/shards/1", {}).value());
  EXPECT_EQ(EnsureJobLayers(*shard, {{17, "normals", LayerKind::kValues}}).code(),
            StatusCode::kBadInput);
}

TEST(ShardedJob, AScanOverAWorkersShareOfThePointsIsSplitIntoBandsOfTileRows) {
  TempDir dir;
  const std::string archive = dir.Sub("a");
  ShardedArchive(dir, archive, 2);
  // 20 x 20 to 50 x 20 points in tiles of 16: two tile rows each. On 4 workers a share is a
  // quarter of the points: the two largest scans exceed it and are split, one band a tile row.
  EXPECT_TRUE(PlanShardedJob(archive, "", kOutputs, 2, true)->bands.empty());
  EXPECT_TRUE(PlanShardedJob(archive, "", kOutputs, 4, false)->bands.empty());
  const auto plan = PlanShardedJob(archive, "", kOutputs, 4, true);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  ASSERT_EQ(plan->bands.size(), 4u);
  std::vector<std::uint32_t> whole;
  for (const JobStore& store : plan->stores)
    whole.insert(whole.end(), store.scans.begin(), store.scans.end());
  std::sort(whole.begin(), whole.end());
  EXPECT_EQ(whole, (std::vector<std::uint32_t>{0, 1}));
  EXPECT_EQ(plan->scans(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    const JobBand& band = plan->bands[i];
    EXPECT_EQ(band.scan, 2 + i / 2);
    EXPECT_EQ(band.row_begin, i % 2);
    EXPECT_EQ(band.row_end, i % 2 + 1);
    EXPECT_EQ(band.directory, BandDirectory(archive, band.worker));
    EXPECT_NE(band.home.find(archive + "/shards/"), std::string::npos) << band.home;
  }
  EXPECT_NE(plan->bands[0].worker, plan->bands[1].worker);
  const auto decoded = DecodeJobPlan(EncodeJobPlan(*plan));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(decoded->bands, plan->bands);
  EXPECT_EQ(DecodeJobPlan("band 0 5 2 3 1 4 /a /b\n").status().code(), StatusCode::kCorruption);

  // A band whose work did not finish is named when its scan is folded, and nothing is removed.
  const JobBand& first = plan->bands[0];
  ASSERT_TRUE(RunWorkerStores(
                  *plan, first.worker, [](TileStore&, const JobStore&) { return Status::Ok(); },
                  [](const TileStore&, TileStore&, const JobBand&) { return Status::Ok(); })
                  .ok());
  EXPECT_TRUE(std::filesystem::exists(first.directory + "/data.mdb"));
  const auto folded = FoldBands(*plan, 64u << 20);
  ASSERT_FALSE(folded.ok());
  EXPECT_EQ(folded.status().code(), StatusCode::kNotFound);
  EXPECT_NE(folded.status().message().find("tile rows 0-0 of scan 2"), std::string::npos)
      << folded.status().message();
  EXPECT_TRUE(std::filesystem::exists(first.directory + "/data.mdb"));
  EXPECT_EQ(
      RunWorkerStores(*plan, first.worker, [](TileStore&, const JobStore&) { return Status::Ok(); })
          .code(),
      StatusCode::kInternal);
}

// Eight scans of 20 x 20 points in one store (one shard: the archive as an unsharded ingest
// leaves it, one store) on 4 workers: the scans are the units, two a worker; the store's writer
// visits its own two, each other worker its two as bands of all their tile rows.
TEST(ShardedJob, ManySmallScansOfOneStoreAreSpreadOverTheWorkers) {
  TempDir dir;
  IngestOptions options;
  options.archive = dir.Sub("a");
  options.tile_size = 16;
  options.threads = 1;
  options.progress = ProgressMode::kNone;
  for (std::uint32_t i = 0; i < 8; ++i) {
    options.files.push_back(dir.Sub("f" + std::to_string(i) + ".ptx"));
    testing::WritePtxFile(options.files.back(), {{.columns = 20, .rows = 20, .seed = i}});
  }
  ASSERT_TRUE(testing::IngestShardsInTurn(options, 1).ok());
  const auto plan = PlanShardedJob(options.archive, "", kOutputs, 4, true);
  ASSERT_TRUE(plan.ok()) << plan.status().ToString();
  std::vector<std::uint64_t> share(4, 0);  // scans a worker visits
  std::vector<std::uint32_t> scans;
  ASSERT_EQ(plan->stores.size(), 1u);
  const JobStore& store = plan->stores[0];
  share[store.worker] += store.scans.size();
  scans = store.scans;
  EXPECT_EQ(store.scans.size(), 2u);
  for (const JobBand& band : plan->bands) {
    ++share[band.worker];
    scans.push_back(band.scan);
    EXPECT_NE(band.worker, store.worker);
    EXPECT_EQ(band.row_begin, 0u);
    EXPECT_EQ(band.row_end, 2u);  // 20 rows in tiles of 16: the whole scan
    EXPECT_EQ(band.home, store.directory);
    EXPECT_EQ(band.directory, BandDirectory(options.archive, band.worker));
  }
  EXPECT_EQ(share, std::vector<std::uint64_t>(4, 2)) << "two scans a worker";
  std::sort(scans.begin(), scans.end());
  EXPECT_EQ(scans, (std::vector<std::uint32_t>{0, 1, 2, 3, 4, 5, 6, 7}));
  EXPECT_EQ(plan->scans(), 8u);
  const auto decoded = DecodeJobPlan(EncodeJobPlan(*plan));
  ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
  EXPECT_EQ(decoded->bands, plan->bands);
  // Detection (no row bands: its regions span the scan) keeps the store as its unit.
  const auto whole = PlanShardedJob(options.archive, "", kOutputs, 4, false);
  ASSERT_TRUE(whole.ok());
  EXPECT_TRUE(whole->bands.empty());
  ASSERT_EQ(whole->stores.size(), 1u);
  EXPECT_EQ(whole->stores[0].scans.size(), 8u);
}

TEST(ShardedJob, StoresThatDisagreeOnALayerIdAreRefused) {
  TempDir dir;
  const std::string archive = dir.Sub("a");
  ShardedArchive(dir, archive, 2);
  PutLayerInto(archive + "/shards/0", {16, "normals", LayerKind::kValues});
  PutLayerInto(archive + "/shards/1", {17, "normals", LayerKind::kValues});
  const auto plan = PlanShardedJob(archive, "", kOutputs, 2);
  ASSERT_FALSE(plan.ok());
  EXPECT_EQ(plan.status().code(), StatusCode::kBadInput);
  EXPECT_NE(plan.status().message().find("not shards of one archive"), std::string::npos);
  EXPECT_EQ(PlanShardedJob(dir.Sub("none"), "", kOutputs, 2).status().code(),
            StatusCode::kNotFound);
}

}  // namespace
}  // namespace asbuilt
