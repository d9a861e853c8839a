// `asbuilt ingest --cluster local:N` and `asbuilt merge` as a user runs them: 8 simulated scans by
// 4 MPI workers on this machine (oversubscribed), against the single-process ingest of the same
// files; a worker killed by SIGKILL mid-job; the federated archive before the merge.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "storage/archive_meta.hpp"
#include "storage/blob_codec.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/sharded_archive.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"
#include "tests/tools/cluster/cluster_fixture.hpp"
#include "tools/cluster/cluster_spec.hpp"
#include "tools/cluster/local_launch.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::IngestArgs;
using testing::Ranks;
using testing::SimulatedScans;
using testing::TempDir;

// `info --json` without what depends on how the bytes lie on disk.
nlohmann::json Info(const std::string& archive) {
  const auto info = Cli({"info", archive, "--json"});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  auto json = nlohmann::json::parse(info.out.empty() ? "{}" : info.out);
  json.erase("bytes");
  json.erase("bytes_per_point");
  json.erase("snapshot");
  return json;
}

std::string Exported(const std::string& archive, const std::string& scan, const TempDir& dir) {
  const std::string out = dir.Sub("export-" + scan + ".ply");
  const auto exported = Cli({"export-points", archive, "--scan", scan, "-o", out, "-q"});
  EXPECT_EQ(exported.exit_code, 0) << exported.err;
  std::ifstream in(out, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(ClusterCli, FourWorkersFederateAndMergeIntoTheSingleProcessArchive) {
  TempDir dir;
  const auto files = SimulatedScans(dir, 8, "180x90");
  testing::SingleProcess(dir, files, {});
  const std::string archive = dir.Sub("cluster");
  const auto job = Cli(IngestArgs(archive, files, {"--cluster", "local:4"}));
  ASSERT_EQ(job.exit_code, 0) << job.out << job.err;
  EXPECT_NE(job.out.find("4 worker(s) done"), std::string::npos) << job.out;
  for (int k = 0; k < 4; ++k)
    EXPECT_TRUE(std::filesystem::exists(archive + "/shards/" + std::to_string(k) + "/data.mdb"));
  // Before the merge: one archive to info and export-points, across the shards.
  const nlohmann::json federated = Info(archive);
  ASSERT_EQ(federated["scans"].size(), 8u) << federated.dump();
  EXPECT_EQ(Exported(archive, "scan5-0", dir), Exported(dir.Sub("single"), "scan5-0", dir));

  const auto merged = Cli({"merge", archive});
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_NE(merged.out.find("merged 4 shard(s): 8 scan(s)"), std::string::npos) << merged.out;
  EXPECT_FALSE(std::filesystem::exists(archive + "/shards"));
  const std::string difference = testing::FirstDifference(
      testing::DumpTilesAndMeta(archive), testing::DumpTilesAndMeta(dir.Sub("single")));
  EXPECT_TRUE(difference.empty()) << difference;
  EXPECT_EQ(Info(archive), federated);
  EXPECT_EQ(Info(archive), Info(dir.Sub("single")));
  EXPECT_EQ(Cli({"verify", archive}).exit_code, 0);
  // Merged, there is nothing left to merge.
  EXPECT_EQ(Cli({"merge", archive}).exit_code, 2);
}

TEST(ClusterCli, AWorkerKilledMidJobLeavesTheUninterruptedResultAfterARerun) {
  TempDir dir;
  const auto files = SimulatedScans(dir, 8, "480x240");
  testing::SingleProcess(dir, files, {});
  std::mt19937 rng(24);
  int kills = 0;
  for (int attempt = 0; attempt < 6 && kills == 0; ++attempt) {
    const std::string archive = dir.Sub("cluster" + std::to_string(attempt));
    auto child = testing::StartCli(IngestArgs(archive, files, {"--cluster", "local:4"}));
    // Once a shard holds data, a rank is mid-ingest: kill one at a random moment after.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    bool killed = false;
    while (!testing::HasExited(child->pid()) && std::chrono::steady_clock::now() < deadline) {
      if (std::filesystem::exists(archive + "/shards/0/data.mdb")) {
        std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 60));
        const auto ranks = Ranks(child->pid());
        if (!ranks.empty()) {
          killed = ::kill(ranks[rng() % ranks.size()], SIGKILL) == 0;
          break;
        }
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    const int code = child->Wait();
    if (!killed || code == 0) continue;  // the kill came too late: try again
    ++kills;
    const auto rerun = Cli(IngestArgs(archive, files, {"--cluster", "local:4"}));
    ASSERT_EQ(rerun.exit_code, 0) << rerun.out << rerun.err;
    const auto merged = Cli({"merge", archive});
    ASSERT_EQ(merged.exit_code, 0) << merged.err;
    const std::string difference = testing::FirstDifference(
        testing::DumpTilesAndMeta(archive), testing::DumpTilesAndMeta(dir.Sub("single")));
    EXPECT_TRUE(difference.empty()) << difference;
    EXPECT_EQ(Cli({"verify", archive}).exit_code, 0);
  }
  EXPECT_EQ(kills, 1) << "no SIGKILL landed mid-job in 6 attempts";
}

TEST(ClusterCli, AnotherJobOnUnmergedShardsIsRefusedNamingMerge) {
  TempDir dir;
  const auto files = SimulatedScans(dir, 3, "90x45");
  const std::string archive = dir.Sub("cluster");
  ASSERT_EQ(Cli(IngestArgs(archive, files, {"--cluster", "local:2"})).exit_code, 0);
  const auto other = Cli(IngestArgs(archive, files, {"--cluster", "local:3"}));
  EXPECT_NE(other.exit_code, 0);
  EXPECT_NE(other.err.find("asbuilt merge"), std::string::npos) << other.err;
  // The same job again finds every file ingested.
  const auto again = Cli(IngestArgs(archive, files, {"--cluster", "local:2"}));
  EXPECT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("already ingested"), std::string::npos) << again.out;
  const auto usage = Cli(IngestArgs(archive, files, {"--cluster", "local:0"}));
  EXPECT_EQ(usage.exit_code, 1);
  EXPECT_NE(usage.err.find("local:N"), std::string::npos) << usage.err;
}

TEST(ClusterCli, AShardThatFailsVerifyIsNamedAndRecomputedByTheJobRerun) {
  TempDir dir;
  const auto files = SimulatedScans(dir, 4, "90x45");
  const std::string single = testing::SingleProcess(dir, files, {});
  const std::string archive = testing::Distributed(dir, "cluster", files, {}, 2);
  const std::string shard = archive + "/shards/1";
  ASSERT_TRUE(testing::DamageFirstTile(shard).ok());
  const auto verified = Cli({"verify", archive});
  EXPECT_EQ(verified.exit_code, 3);
  EXPECT_NE(verified.err.find("shard " + shard), std::string::npos) << verified.err;
  const auto merged = Cli({"merge", archive});
  EXPECT_EQ(merged.exit_code, 3);
  EXPECT_NE(merged.err.find("shard 1"), std::string::npos) << merged.err;
  EXPECT_EQ(Cli({"verify", archive, "--repair"}).exit_code, 1);
  // The same job again names the damaged shard, drops it and ingests its partitions anew; the
  // sound shard's files are skipped.
  const auto rerun = Cli(IngestArgs(archive, files, {"--cluster", "local:2"}));
  ASSERT_EQ(rerun.exit_code, 0) << rerun.out << rerun.err;
  EXPECT_NE(rerun.out.find("shard 1 (" + shard + ") fails verify"), std::string::npos) << rerun.out;
  EXPECT_EQ(rerun.out.find("shard 0 ("), std::string::npos) << rerun.out;
  EXPECT_NE(rerun.out.find("already ingested"), std::string::npos) << rerun.out;
  EXPECT_EQ(Cli({"verify", archive}).exit_code, 0);
  ASSERT_EQ(Cli({"merge", archive}).exit_code, 0);
  const std::string difference = testing::FirstDifference(testing::DumpTilesAndMeta(archive),
                                                          testing::DumpTilesAndMeta(single));
  EXPECT_TRUE(difference.empty()) << difference;
}

TEST(ClusterSpec, ParsesLocalAndMpiAndRefusesTheRest) {
  EXPECT_EQ(cluster::ParseClusterSpec("local:4").value().workers, 4u);
  EXPECT_EQ(cluster::ParseClusterSpec("mpi").value().kind, cluster::ClusterSpec::Kind::kMpi);
  for (const char* bad : {"local:", "local:0", "local:x", "local:4x", "dask", ""})
    EXPECT_EQ(cluster::ParseClusterSpec(bad).status().code(), StatusCode::kInvalidArgument) << bad;
}

TEST(ClusterSpec, EachRankRunsTheCommandAsMpiWithItsShareOfTheCores) {
  EXPECT_EQ(cluster::RankArguments(4, {"ingest", "a", "f", "--cluster", "local:4"}, 2),
            (std::vector<std::string>{"ingest", "a", "f", "--cluster", "mpi", "--threads", "1"}));
  EXPECT_EQ(cluster::RankArguments(2, {"ingest", "a", "--cluster=local:2", "--threads", "3"}, 8),
            (std::vector<std::string>{"ingest", "a", "--cluster=mpi", "--threads", "3"}));
  EXPECT_EQ(cluster::RankArguments(2, {"ingest", "--cluster", "local:2"}, 8).back(), "4");
}

}  // namespace
}  // namespace asbuilt
