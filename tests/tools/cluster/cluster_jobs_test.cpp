// The visitors and `detect` with `--cluster local:N` as a user runs them (issue 24): 8 simulated
// scans ingested by 4 MPI workers, then normals, smooth, mesh and detect across the shards,
// against one process over the single-process ingest — tile for tile after `merge`, and through
// the federated archive before it (export-points, export-mesh, image); a worker SIGKILLed
// mid-smooth and mid-detect, then the same command rerun; SIGTERM to rank 0 stopping every worker.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <thread>

#include "tests/support/archive_dump.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"
#include "tests/tools/cluster/cluster_fixture.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::Cluster;
using testing::Difference;
using testing::Distributed;
using testing::Job;
using testing::Ranks;
using testing::SimulatedScans;
using testing::SingleProcess;
using testing::TempDir;

std::string Exported(const std::string& archive, const std::string& scan, const std::string& layer,
                     const TempDir& dir) {
  const std::string out = dir.Sub("export-" + layer + ".ply");
  const auto exported =
      Cli({"export-points", archive, "--scan", scan, "--layer", layer, "-o", out, "-q"});
  EXPECT_EQ(exported.exit_code, 0) << exported.err;
  std::ifstream in(out, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The file `asbuilt COMMAND ARCHIVE ARGS... -o FILE` writes (command first in `command`).
std::string Output(const std::string& archive, const std::vector<std::string>& command,
                   const TempDir& dir) {
  const std::string out = dir.Sub(command[0] + (command[0] == "image" ? ".png" : ".ply"));
  std::vector<std::string> args = {command[0], archive};
  args.insert(args.end(), command.begin() + 1, command.end());
  args.insert(args.end(), {"-o", out, "-q"});
  const auto run = Cli(args);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  std::ifstream in(out, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A primitives table without its timings.
nlohmann::json Table(const std::string& file) {
  std::ifstream in(file);
  nlohmann::json table = nlohmann::json::parse(in, nullptr, false);
  if (table.is_object())
    for (nlohmann::json& scan : table["scans"])
      scan.erase("seconds");
  return table;
}

TEST(ClusterJobs, FourWorkersRunTheVisitorsOverEightScansAsOneProcessTileForTile) {
  TempDir dir;
  const auto files = SimulatedScans(dir, 8, "180x90");
  const std::string single = SingleProcess(dir, files, {"normals", "smooth", "mesh"});
  const std::string archive = Distributed(dir, "cluster", files, {"normals"});
  // Whole-job progress from rank 0, and the job's closing line.
  const auto smooth = Cli(Job("smooth", archive, {"--cluster", "local:4", "--progress", "json"}));
  ASSERT_EQ(smooth.exit_code, 0) << smooth.err;
  EXPECT_NE(smooth.out.find("8 scan(s) in 4 store(s) on 4 worker(s)"), std::string::npos)
      << smooth.out;
  const std::size_t last = smooth.err.rfind("{\"done\":true");
  ASSERT_NE(last, std::string::npos) << smooth.err;
  const auto progress = nlohmann::json::parse(smooth.err.substr(last, smooth.err.find('\n', last)));
  EXPECT_EQ(progress["scans_done"], 8);
  EXPECT_EQ(progress["points_done"], progress["points"]);
  EXPECT_EQ(progress["workers"], 4);
  // One process over the unmerged shards does every store's scans.
  const auto mesh = Cli(Job("mesh", archive));
  ASSERT_EQ(mesh.exit_code, 0) << mesh.err;
  std::size_t meshed = 0;
  for (std::size_t at = mesh.out.find("-> layer mesh"); at != std::string::npos;
       at = mesh.out.find("-> layer mesh", at + 1))
    ++meshed;
  EXPECT_EQ(meshed, 8u) << mesh.out;
  // Before the merge the federated archive reads every layer as the single-process one.
  for (const char* layer : {"normals", "smoothed"})
    EXPECT_EQ(Exported(archive, "scan6-0", layer, dir), Exported(single, "scan6-0", layer, dir))
        << layer;
  for (const std::vector<std::string>& read :
       {std::vector<std::string>{"export-mesh", "--scan", "scan3-0"},
        std::vector<std::string>{"image", "--scan", "scan3-0", "--kind", "normals"}})
    EXPECT_EQ(Output(archive, read, dir), Output(single, read, dir)) << read[0];
  ASSERT_EQ(Cli({"merge", archive}).exit_code, 0);
  const std::string difference = Difference(archive, single);
  EXPECT_TRUE(difference.empty()) << difference;
  EXPECT_EQ(Cli({"verify", archive}).exit_code, 0);
}

// Runs `args` and SIGKILLs one of its ranks at a random moment once they all run; true when the
// kill landed before the job ended (its exit code is then not 0).
bool KilledMidJob(const std::vector<std::string>& args, std::mt19937& rng) {
  auto child = testing::StartCli(args);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  bool killed = false;
  while (!testing::HasExited(child->pid()) && std::chrono::steady_clock::now() < deadline) {
    const auto ranks = Ranks(child->pid());
    if (ranks.size() == 4) {
      std::this_thread::sleep_for(std::chrono::milliseconds(300 + rng() % 2500));
      killed = ::kill(ranks[rng() % ranks.size()], SIGKILL) == 0;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return child->Wait() != 0 && killed;
}

// `more` with each word OUT made ARCHIVE.json (detect's table).
std::vector<std::string> Outputs(std::vector<std::string> more, const std::string& archive) {
  for (std::string& word : more)
    if (word == "OUT") word = archive + ".json";
  return more;
}

// A worker SIGKILLed during `command` on 4 workers, the command rerun, then merged: the
// archive the single process writes (and, for detect, its table).
void KillRerunAndCompare(const std::string& command, const std::vector<std::string>& more,
                         std::uint32_t seed) {
  TempDir dir;
  const auto files = SimulatedScans(dir, 8, "300x150");
  const std::string single = SingleProcess(dir, files, {"normals"});
  const auto once = Cli(Job(command, single, Outputs(more, single)));
  ASSERT_EQ(once.exit_code, 0) << once.err;
  const std::string before = Distributed(dir, "before", files, {"normals"});
  std::mt19937 rng(seed);
  int kills = 0;
  for (int attempt = 0; attempt < 4 && kills == 0; ++attempt) {
    const std::string archive = dir.Sub("cluster" + std::to_string(attempt));
    std::filesystem::copy(before, archive, std::filesystem::copy_options::recursive);
    const std::vector<std::string> cluster_more = Outputs(more, archive);
    if (!KilledMidJob(Cluster(command, archive, cluster_more), rng)) continue;
    ++kills;
    const auto rerun = Cli(Cluster(command, archive, cluster_more));
    ASSERT_EQ(rerun.exit_code, 0) << rerun.out << rerun.err;
    if (command == "detect") {
      EXPECT_EQ(Table(archive + ".json"), Table(single + ".json"));
    }
    ASSERT_EQ(Cli({"merge", archive}).exit_code, 0);
    const std::string difference = Difference(archive, single);
    EXPECT_TRUE(difference.empty()) << difference;
  }
  EXPECT_EQ(kills, 1) << "no SIGKILL landed mid-" << command << " in 4 attempts";
}

// One scan on 4 workers: each takes a band of its tile rows (the scan holds more than a worker's
// share), reads the band and its halo from the base and writes into a band store of its own;
// rank 0 folds the bands into the base. Normals, then smooth with a worker SIGKILLed mid-job and
// rerun: the base is the single process's, tile for tile, ledger included.
TEST(ClusterJobs, FourWorkersSplitOneScanIntoRowBandsAsOneProcessTileForTile) {
  TempDir dir;
  const auto files = SimulatedScans(dir, 1, "480x240");
  const std::string single = SingleProcess(dir, files, {"normals", "smooth"});
  const std::string before = SingleProcess(dir, files, {}, "before");
  const auto normals = Cli(Cluster("normals", before, {"--progress", "json"}));
  ASSERT_EQ(normals.exit_code, 0) << normals.out << normals.err;
  for (const char* rows : {"tile rows 0-1:", "tile rows 2-3:", "tile rows 4-5:", "tile rows 6-7:"})
    EXPECT_NE(normals.out.find(rows), std::string::npos) << normals.out;
  EXPECT_NE(normals.out.find("4 row band(s) of 1 scan(s) folded"), std::string::npos)
      << normals.out;
  // The whole-job progress counts the scan whose bands four ranks finished (each rank's quarter
  // was once truncated to no scan).
  const std::size_t last = normals.err.rfind("{\"done\":true");
  ASSERT_NE(last, std::string::npos) << normals.err;
  const auto progress =
      nlohmann::json::parse(normals.err.substr(last, normals.err.find('\n', last) - last));
  EXPECT_EQ(progress["scans_done"], 1);
  EXPECT_EQ(progress["points_done"], progress["points"]);
  EXPECT_FALSE(std::filesystem::exists(before + "/bands"));
  std::mt19937 rng(26);
  int kills = 0;
  for (int attempt = 0; attempt < 4 && kills == 0; ++attempt) {
    const std::string archive = dir.Sub("banded" + std::to_string(attempt));
    std::filesystem::copy(before, archive, std::filesystem::copy_options::recursive);
    if (!KilledMidJob(Cluster("smooth", archive), rng)) continue;
    ++kills;
    const auto rerun = Cli(Cluster("smooth", archive));
    ASSERT_EQ(rerun.exit_code, 0) << rerun.out << rerun.err;
    EXPECT_FALSE(std::filesystem::exists(archive + "/bands"));
    // Once more after the end: each band finds its scan's store complete; nothing is redone.
    const auto again = Cli(Cluster("smooth", archive));
    ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
    EXPECT_NE(again.out.find("folded into their stores: 0 tile(s) copied"), std::string::npos)
        << again.out;
    EXPECT_EQ(again.out.find("(0 done before"), std::string::npos) << again.out;
    const std::string difference = Difference(archive, single);
    EXPECT_TRUE(difference.empty()) << difference;
  }
  EXPECT_EQ(kills, 1) << "no SIGKILL landed mid-smooth in 4 attempts";
}

// Eight scans ingested by one process (one store) on 4 workers: the scans, not the store, are
// the units — the base's writer visits two, each other worker two as bands of all their rows,
// folded into the base — and the archive is the single process's, tile for tile.
TEST(ClusterJobs, FourWorkersSpreadAnUnshardedArchivesScansAsOneProcessTileForTile) {
  TempDir dir;
  const auto files = SimulatedScans(dir, 8, "180x90");
  const std::string single = SingleProcess(dir, files, {"normals", "smooth"});
  const std::string archive = SingleProcess(dir, files, {}, "spread");
  for (const char* command : {"normals", "smooth"}) {
    const auto run = Cli(Cluster(command, archive));
    ASSERT_EQ(run.exit_code, 0) << run.out << run.err;
    EXPECT_NE(run.out.find("6 row band(s) of 6 scan(s) folded"), std::string::npos) << run.out;
    EXPECT_NE(run.out.find("8 scan(s) in 1 store(s) and 6 row band(s) on 4 worker(s)"),
              std::string::npos)
        << run.out;
  }
  EXPECT_FALSE(std::filesystem::exists(archive + "/bands"));
  const std::string difference = Difference(archive, single);
  EXPECT_TRUE(difference.empty()) << difference;
}

TEST(ClusterJobs, AWorkerKilledMidSmoothLeavesTheUninterruptedResultAfterARerun) {
  KillRerunAndCompare("smooth", {}, 24);
}

TEST(ClusterJobs, AWorkerKilledMidDetectLeavesTheUninterruptedResultAfterARerun) {
  KillRerunAndCompare("detect", {"-o", "OUT"}, 25);
}

// The tiles and the tiles done before of every "scan ...: N tiles (M done before" line.
std::pair<std::uint64_t, std::uint64_t> TilesAndDoneBefore(const std::string& out) {
  std::uint64_t tiles = 0, before = 0;
  std::istringstream lines(out);
  std::string line;
  while (std::getline(lines, line)) {
    unsigned long long n = 0, m = 0;
    const std::size_t at = line.find(": ", line.find("-> layer"));
    if (at != std::string::npos &&
        std::sscanf(line.c_str() + at, ": %llu tiles (%llu done before", &n, &m) == 2) {
      tiles += n;
      before += m;
    }
  }
  return {tiles, before};
}

TEST(ClusterJobs, SigtermToRankZeroStopsEveryWorkerAndTheRerunResumes) {
  TempDir dir;
  // Long enough that the job is still running when the signal lands: on an idle machine 240x120
  // scans were smoothed within one progress round (0.5 s) of the first report.
  const auto files = SimulatedScans(dir, 8, "480x240");
  const std::string single = SingleProcess(dir, files, {"normals", "smooth"});
  const std::string archive = Distributed(dir, "cluster", files, {"normals"});
  testing::Pipe errors;
  auto child = testing::StartCli(
      Job("smooth", archive, {"--cluster", "local:4", "--progress", "json"}), nullptr, &errors);
  errors.CloseWrite();
  // Once rank 0 reports points done, SIGTERM to rank 0 alone.
  std::string seen;
  bool signalled = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(40);
  while (!signalled && std::chrono::steady_clock::now() < deadline) {
    if (!errors.Readable(100)) continue;
    char chunk[4096];
    const ssize_t got = ::read(errors.read_fd(), chunk, sizeof chunk);
    if (got <= 0) break;
    seen.append(chunk, static_cast<std::size_t>(got));
    for (std::size_t end = seen.find('\n'); end != std::string::npos && !signalled;
         end = seen.find('\n')) {
      const auto line = nlohmann::json::parse(seen.substr(0, end), nullptr, false);
      seen.erase(0, end + 1);
      if (!line.is_object() || line.value("points_done", 0) == 0 || line.value("done", true))
        continue;
      for (const pid_t rank : Ranks(child->pid()))
        if (testing::MpiRank(rank) == 0) signalled = ::kill(rank, SIGTERM) == 0;
    }
  }
  const std::string rest = errors.ReadAll();
  const int code = child->Wait();
  ASSERT_TRUE(signalled) << seen << rest;
  EXPECT_NE(code, 0) << rest;
  EXPECT_NE(rest.find("interrupted after"), std::string::npos) << rest;
  const auto rerun = Cli(Cluster("smooth", archive));
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  const auto [tiles, before] = TilesAndDoneBefore(rerun.out);
  EXPECT_GT(before, 0u) << rerun.out;     // the stopped job's tiles stayed
  EXPECT_LT(before, tiles) << rerun.out;  // and it stopped before the end
  ASSERT_EQ(Cli({"merge", archive}).exit_code, 0);
  const std::string difference = Difference(archive, single);
  EXPECT_TRUE(difference.empty()) << difference;
}

}  // namespace
}  // namespace asbuilt
