// The library half of a distributed ingest, without an engine: every shard ingested in turn in
// this process, as MPI ranks would ingest them at once (tools/cluster/ runs them under MPI).
#include "engine/ingest/sharded_ingest.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/archive/archive_federation.hpp"
#include "engine/archive/archive_merge.hpp"
#include "engine/archive/archive_verify.hpp"
#include "storage/blob_codec.hpp"
#include "storage/tile_key.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/sharded_archive.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::PtxScanSpec;
using testing::TempDir;

IngestOptions Options(const std::string& archive, std::vector<std::string> files) {
  IngestOptions options;
  options.archive = archive;
  options.files = std::move(files);
  options.tile_size = 16;
  options.threads = 1;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  return options;
}

// Five files; the second holds three scans, so ids are not file positions.
std::vector<std::string> WriteFiles(const TempDir& dir) {
  std::vector<std::string> files;
  for (std::uint32_t i = 0; i < 5; ++i) {
    std::vector<PtxScanSpec> scans = {{.columns = 40 + 8 * i, .rows = 30, .seed = i + 1}};
    if (i == 1) {
      scans.push_back({.columns = 24, .rows = 20, .seed = 11});
      scans.push_back({.columns = 33, .rows = 17, .seed = 12});
    }
    files.push_back(dir.Sub("f" + std::to_string(i) + ".ptx"));
    testing::WritePtxFile(files.back(), scans);
  }
  return files;
}

// The job as the ranks run it: plan from counts, then each shard.
ShardCatalogue RunJob(const IngestOptions& options, std::uint32_t shards) {
  auto plan = testing::IngestShardsInTurn(options, shards);
  EXPECT_TRUE(plan.ok()) << plan.status().ToString();
  return plan.ok() ? *plan : ShardCatalogue{};
}

TEST(ShardedIngest, CountsScansAsIngestMakesThem) {
  TempDir dir;
  const auto files = WriteFiles(dir);
  EXPECT_EQ(CountSourceScans(files[0], 1u << 26).value(), 1u);
  EXPECT_EQ(CountSourceScans(files[1], 1u << 26).value(), 3u);
  // A scan cut short is bad input naming the file, as its ingest would be.
  const std::string cut = dir.Sub("cut.ptx");
  {
    std::ifstream in(files[1]);
    std::ofstream out(cut);
    std::string line;
    for (int n = 0; n < 1500 && std::getline(in, line); ++n)
      out << line << "\n";
  }
  const auto counted = CountSourceScans(cut, 1u << 26);
  ASSERT_FALSE(counted.ok());
  EXPECT_EQ(counted.status().code(), StatusCode::kBadInput);
  EXPECT_NE(counted.status().message().find("cut.ptx"), std::string::npos);
  EXPECT_EQ(CountSourceScans("-", 1u << 26).status().code(), StatusCode::kInvalidArgument);
}

TEST(ShardedIngest, AssignsLargestFirstOntoTheLeastLoadedShard) {
  EXPECT_EQ(AssignShards({5, 1, 4, 2, 3}, 2), (std::vector<std::uint32_t>{0, 0, 1, 0, 1}));
  EXPECT_EQ(AssignShards({7, 7, 7}, 4), (std::vector<std::uint32_t>{0, 1, 2}));
  EXPECT_EQ(AssignShards({}, 3), std::vector<std::uint32_t>{});
}

TEST(ShardedIngest, ShardsFederateAndMergeIntoTheSingleProcessArchive) {
  TempDir dir;
  const auto files = WriteFiles(dir);
  ASSERT_TRUE(Ingest(Options(dir.Sub("single"), files), nullptr).ok());
  const IngestOptions options = Options(dir.Sub("sharded"), files);
  const ShardCatalogue plan = RunJob(options, 3);
  EXPECT_EQ(plan.partitions[1].first_scan_id, 1u);
  EXPECT_EQ(plan.partitions[2].first_scan_id, 4u);

  ArchiveSummary federated, single;
  {
    const auto archive = FederatedArchive::Open(options.archive, {.read_only = true}).value();
    EXPECT_EQ(archive.shards(), 3u);
    federated = SummarizeFederated(archive).value();
    const auto located = archive.FindScan("f1-2").value();
    EXPECT_EQ(located.scan.id, 3u);
    EXPECT_NE(located.store, &archive.base());
    const auto alone = FederatedArchive::Open(dir.Sub("single"), {.read_only = true}).value();
    single = SummarizeFederated(alone).value();
  }
  ASSERT_EQ(federated.scans.size(), 7u);
  auto merged = MergeShards(options.archive);
  ASSERT_TRUE(merged.ok()) << merged.status().ToString();
  EXPECT_EQ(merged->shards, 3u);
  EXPECT_EQ(merged->scans.size(), 7u);
  EXPECT_FALSE(std::filesystem::exists(CataloguePath(options.archive)));
  EXPECT_FALSE(std::filesystem::exists(options.archive + "/shards"));

  for (const Db db : {Db::kTiles, Db::kMeta, Db::kLedger}) {
    const std::string difference = testing::FirstDifference(
        testing::DumpDatabase(options.archive, db), testing::DumpDatabase(dir.Sub("single"), db));
    EXPECT_TRUE(difference.empty()) << "database " << static_cast<int>(db) << ": " << difference;
  }
  const auto store = OpenArchive(options.archive, {.read_only = true}).value();
  EXPECT_TRUE(VerifyArchive(*store).value().ok());
  const ArchiveSummary after = SummarizeArchive(*store).value();
  ASSERT_EQ(after.scans.size(), federated.scans.size());
  for (std::size_t i = 0; i < after.scans.size(); ++i) {
    EXPECT_EQ(after.scans[i].id, federated.scans[i].id);
    EXPECT_EQ(after.scans[i].name, single.scans[i].name);
  }
  EXPECT_EQ(after.usage.size(), federated.usage.size());
  EXPECT_EQ(after.points, federated.points);
  EXPECT_EQ(after.tile_bytes, federated.tile_bytes);
  EXPECT_EQ(after.tile_raw_bytes, single.tile_raw_bytes);
}

TEST(ShardedIngest, MergeRefusesAShardThatFailsVerifyAndCopiesNothingOfIt) {
  TempDir dir;
  const auto files = WriteFiles(dir);
  const IngestOptions options = Options(dir.Sub("sharded"), files);
  RunJob(options, 2);
  ASSERT_TRUE(testing::DamageFirstTile(ShardDirectory(options.archive, 1)).ok());
  const auto merged = MergeShards(options.archive);
  ASSERT_FALSE(merged.ok());
  EXPECT_EQ(merged.status().code(), StatusCode::kCorruption);
  EXPECT_NE(merged.status().message().find("shard 1"), std::string::npos)
      << merged.status().message();
  EXPECT_TRUE(std::filesystem::exists(CataloguePath(options.archive)));
  // Shard 0 went in before shard 1 was found bad; nothing of shard 1 did.
  const auto plan = ReadCatalogue(options.archive).value().value();
  const auto base = OpenArchive(options.archive, {.read_only = true}).value();
  for (const ScanInfo& scan : ReadScans(*base).value()) {
    for (const CataloguePartition& partition : plan.partitions) {
      if (scan.id >= partition.first_scan_id &&
          scan.id < partition.first_scan_id + partition.scans) {
        EXPECT_EQ(partition.shard, 0u) << scan.name;
      }
    }
  }
}

TEST(ShardedIngest, ARerunFollowsItsPlanAndAnotherJobIsRefused) {
  TempDir dir;
  const auto files = WriteFiles(dir);
  const IngestOptions options = Options(dir.Sub("sharded"), files);
  const ShardCatalogue plan = RunJob(options, 2);
  const auto again = PrepareShardedIngest(options, 2);
  ASSERT_TRUE(again.ok()) << again.status().ToString();
  ASSERT_TRUE(again->plan.has_value());
  EXPECT_EQ(*again->plan, plan);
  const auto other = PrepareShardedIngest(options, 3);
  ASSERT_FALSE(other.ok());
  EXPECT_EQ(other.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(other.status().message().find("merge"), std::string::npos);
  IngestOptions fewer = options;
  fewer.files.pop_back();
  EXPECT_EQ(PrepareShardedIngest(fewer, 2).status().code(), StatusCode::kInvalidArgument);
  // Every file of a rerun's shard is already in: nothing is ingested twice.
  const auto report = IngestShard(options, plan, 0, nullptr).value();
  for (const IngestedFile& file : report.files)
    EXPECT_TRUE(file.skipped) << file.path;
}

}  // namespace
}  // namespace asbuilt
