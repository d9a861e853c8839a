// `model auto --cluster local:4` as a user runs it (issue 24): 8 simulated scans ingested by 4
// MPI workers, each worker detecting the scans of its shard and handing rank 0 their primitives,
// rank 0 joining them and writing the model — the model one process makes over the
// single-process ingest, feature for feature (`model list --json`), and so is the one process's
// run over the unmerged shards; a worker SIGKILLed mid-job and the command rerun give it too.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <thread>

#include "tests/support/child_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"
#include "tests/tools/cluster/cluster_fixture.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::Distributed;
using testing::Ranks;
using testing::SimulatedScans;
using testing::SingleProcess;
using testing::TempDir;

std::vector<std::string> Auto(const std::string& archive, std::vector<std::string> more = {}) {
  // Primitives of 60 points up: at 360 x 180 a station's pipes hold a few hundred points.
  std::vector<std::string> args = {"model", archive,      "auto", "--json",       "--memory",
                                   "64M",   "--progress", "none", "--min-points", "60"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

nlohmann::json Json(const std::string& text) {
  return nlohmann::json::parse(text, nullptr, false);
}

nlohmann::json ModelList(const std::string& archive) {
  const auto list = Cli({"model", archive, "list", "--json"});
  EXPECT_EQ(list.exit_code, 0) << list.err;
  return Json(list.out);
}

struct Scans {
  TempDir dir;
  std::vector<std::string> files = SimulatedScans(dir, 8, "360x180");
};

TEST(ClusterModel, FourWorkersModelEightScansAsOneProcessFeatureForFeature) {
  Scans scans;
  const std::string single = SingleProcess(scans.dir, scans.files, {"normals"});
  const auto one = Cli(Auto(single));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const nlohmann::json expected = Json(one.out);
  ASSERT_FALSE(expected["features"].empty()) << one.out;
  const std::string archive = Distributed(scans.dir, "cluster", scans.files, {"normals"});
  const std::string unmerged = scans.dir.Sub("unmerged");
  std::filesystem::copy(archive, unmerged, std::filesystem::copy_options::recursive);
  const auto run = Cli(Auto(archive, {"--cluster", "local:4"}));
  ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
  EXPECT_EQ(Json(run.out), expected) << run.out;
  EXPECT_NE(run.err.find("8 scan(s) in 4 store(s) on 4 worker(s)"), std::string::npos) << run.err;
  EXPECT_EQ(ModelList(archive), ModelList(single));
  // One process over the unmerged shards: each store detected in turn, the same joining.
  const auto over = Cli(Auto(unmerged));
  ASSERT_EQ(over.exit_code, 0) << over.err;
  EXPECT_EQ(Json(over.out), expected);
  EXPECT_EQ(ModelList(unmerged), ModelList(single));
  // A second run is refused by rank 0 before any worker detects, as one process refuses.
  const auto again = Cli(Auto(archive, {"--cluster", "local:4"}));
  EXPECT_NE(again.exit_code, 0);
  EXPECT_NE(again.err.find("--replace makes them again"), std::string::npos) << again.err;
}

TEST(ClusterModel, AWorkerKilledMidJobLeavesTheUninterruptedModelAfterARerun) {
  Scans scans;
  const std::string single = SingleProcess(scans.dir, scans.files, {"normals"});
  ASSERT_EQ(Cli(Auto(single)).exit_code, 0);
  const std::string before = Distributed(scans.dir, "before", scans.files, {"normals"});
  std::mt19937 rng(27);
  int kills = 0;
  for (int attempt = 0; attempt < 4 && kills == 0; ++attempt) {
    const std::string archive = scans.dir.Sub("cluster" + std::to_string(attempt));
    std::filesystem::copy(before, archive, std::filesystem::copy_options::recursive);
    auto child = testing::StartCli(Auto(archive, {"--cluster", "local:4"}));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    bool killed = false;
    while (!testing::HasExited(child->pid()) && std::chrono::steady_clock::now() < deadline) {
      const auto ranks = Ranks(child->pid());
      if (ranks.size() == 4) {
        std::this_thread::sleep_for(std::chrono::milliseconds(300 + rng() % 2000));
        killed = ::kill(ranks[rng() % ranks.size()], SIGKILL) == 0;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    if (child->Wait() == 0 || !killed) continue;
    ++kills;
    // The model is written once, by rank 0, after every worker's detection: a kill before that
    // leaves it as it was, and the same command makes it.
    EXPECT_EQ(ModelList(archive), ModelList(before));
    const auto rerun = Cli(Auto(archive, {"--cluster", "local:4"}));
    ASSERT_EQ(rerun.exit_code, 0) << rerun.out << rerun.err;
    EXPECT_EQ(ModelList(archive), ModelList(single));
  }
  EXPECT_EQ(kills, 1) << "no SIGKILL landed mid-job in 4 attempts";
}

}  // namespace
}  // namespace asbuilt
