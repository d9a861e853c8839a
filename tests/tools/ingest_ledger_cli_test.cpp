// `asbuilt ingest` never deletes a scan behind the user's back (issue 18 item 6), as a user runs
// it: standard input always adds scans and says it cannot resume, a touched file is refused
// naming --replace, --replace keeps ids and names and lists the derived layers it deleted, and a
// replace killed at random moments finishes on a rerun.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_key.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/e57_writer.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::PtxScanSpec;
using testing::RunCommand;
using testing::TempDir;

PtxScanSpec Spec(std::uint32_t columns, std::uint32_t rows, std::uint32_t seed) {
  PtxScanSpec spec;
  spec.columns = columns;
  spec.rows = rows;
  spec.seed = seed;
  spec.no_return_fraction = 0;
  return spec;
}

std::string PtxOf(const PtxScanSpec& spec) {
  return testing::PtxText(spec, testing::MakePtxPoints(spec));
}

nlohmann::json Info(const std::string& archive) {
  const auto info = Cli({"info", archive, "--json"});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  return nlohmann::json::parse(info.out);
}

// The ledger record of `source` ("-": standard input), if the archive has one.
std::optional<SourceProgress> Record(const std::string& archive, const std::string& source) {
  auto store = OpenArchive(archive, {.read_only = true});
  if (!store.ok()) return std::nullopt;
  const std::string path =
      source == "-" ? source : std::filesystem::absolute(source).lexically_normal().string();
  auto record = ReadSourceProgress(**store, path);
  return record.ok() ? *record : std::nullopt;
}

// The scan ids that have tiles.
std::set<std::uint32_t> ScansWithTiles(const std::string& archive) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  std::set<std::uint32_t> ids;
  EXPECT_TRUE(snapshot
                  .ForEach(Db::kTiles, {},
                           [&](auto key, auto) {
                             ids.insert(DecodeTileKey(key).value().scan);
                             return Status::Ok();
                           })
                  .ok());
  return ids;
}

std::string FileBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(IngestLedgerCli, StandardInputTwiceThenAnE57KeepsEveryScan) {
  TempDir dir;
  const std::string archive = dir.Sub("a");
  const std::string ptx = PtxOf(Spec(20, 10, 1));
  for (int run = 0; run < 2; ++run) {
    const auto ingested = RunCommand({ASBUILT_CLI, "ingest", archive, "-"}, ptx);
    ASSERT_EQ(ingested.exit_code, 0) << ingested.err;
  }
  testing::E57TestScan scan;
  scan.records = 500;
  scan.point = [](std::uint64_t i) {
    testing::E57TestPoint p;
    p.a = 3 + 0.001 * static_cast<double>(i);
    p.b = 0.002 * static_cast<double>(i % 25);
    p.c = 0.002 * static_cast<double>(i / 25);
    return p;
  };
  testing::WriteE57File(dir.Sub("hall.e57"), {scan});
  const auto e57 = RunCommand({ASBUILT_CLI, "ingest", archive, "-", "--replace"},
                              FileBytes(dir.Sub("hall.e57")));
  ASSERT_EQ(e57.exit_code, 0) << e57.err;
  EXPECT_NE(e57.out.find("--replace does not apply to standard input"), std::string::npos)
      << e57.out;

  const auto scans = Info(archive)["scans"];
  ASSERT_EQ(scans.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(scans[i]["id"], i);
    EXPECT_EQ(scans[i]["name"], "stdin-" + std::to_string(i));
  }
  const auto exported =
      Cli({"export-points", archive, "--scan", "stdin-1", "-o", "-", "--format", "xyz"});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_EQ(std::count(exported.out.begin(), exported.out.end(), '\n'), 200);
  EXPECT_FALSE(Record(archive, "-").has_value()) << "a finished standard-input ingest's record";
}

TEST(IngestLedgerCli, TouchedFileIsRefusedAndReplaceKeepsTheIdAndListsTheDeletedLayers) {
  TempDir dir;
  const std::string archive = dir.Sub("a"), file = dir.Sub("site.ptx");
  testing::WritePtxFile(file, {Spec(60, 40, 1), Spec(50, 30, 2)});
  ASSERT_EQ(Cli({"ingest", archive, file, "--tile", "16"}).exit_code, 0);
  ASSERT_EQ(Cli({"normals", archive, "-q"}).exit_code, 0);
  ASSERT_EQ(Cli({"mesh", archive, "--scan", "0", "-q"}).exit_code, 0);
  const std::size_t layers = Info(archive)["layers"].size();

  std::filesystem::last_write_time(
      file, std::filesystem::last_write_time(file) + std::chrono::seconds(1));
  const auto refused = Cli({"ingest", archive, file, "--tile", "16"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  EXPECT_NE(refused.err.find(file + ": changed since its ingest (modified "), std::string::npos)
      << refused.err;
  EXPECT_NE(refused.err.find("rerun with --replace"), std::string::npos) << refused.err;
  EXPECT_EQ(Info(archive)["layers"].size(), layers) << "the refusal deleted something";

  const auto replaced = Cli({"ingest", archive, file, "--tile", "16", "--replace"});
  ASSERT_EQ(replaced.exit_code, 0) << replaced.err;
  EXPECT_NE(replaced.out.find("scan 0 site-0: replaced under the same id and name; derived layers "
                              "deleted: normals, mesh"),
            std::string::npos)
      << replaced.out;
  EXPECT_NE(replaced.out.find("scan 1 site-1: replaced under the same id and name; derived layers "
                              "deleted: normals"),
            std::string::npos)
      << replaced.out;
  const auto info = Info(archive);
  ASSERT_EQ(info["scans"].size(), 2u);
  EXPECT_EQ(info["scans"][0]["id"], 0);
  EXPECT_EQ(info["scans"][0]["name"], "site-0");
  for (const auto& layer : info["layers"])
    EXPECT_EQ(layer["name"], "points") << layer.dump();
  // A script that says --scan 0 goes on working.
  EXPECT_EQ(Cli({"normals", archive, "--scan", "0", "-q"}).exit_code, 0);
  const auto again = Cli({"ingest", archive, file});
  EXPECT_NE(again.out.find("already ingested"), std::string::npos) << again.out;
}

TEST(IngestLedgerCli, SigkillDuringReplaceThenRerunKeepsTheIdsAndGivesTheUninterruptedArchive) {
  TempDir dir;
  const std::string file = dir.Sub("site.ptx");
  testing::WritePtxFile(file, {Spec(100, 50, 1), Spec(80, 40, 2)});
  for (const char* archive : {"reference", "a"}) {
    ASSERT_EQ(Cli({"ingest", dir.Sub(archive), file, "--tile", "16"}).exit_code, 0);
    ASSERT_EQ(Cli({"normals", dir.Sub(archive), "-q"}).exit_code, 0);
  }
  testing::WritePtxFile(file, {Spec(800, 600, 3), Spec(300, 200, 4), Spec(150, 300, 5)});
  const std::vector<std::string> replace = {file, "--tile", "16", "--memory", "16M", "--replace"};
  auto args = [&](const std::string& archive) {
    std::vector<std::string> all = {"ingest", archive};
    all.insert(all.end(), replace.begin(), replace.end());
    return all;
  };
  const auto reference = Cli(args(dir.Sub("reference")));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;

  // Each run is killed at a random moment after the ledger changed (the plan, then each commit).
  std::mt19937 rng(18);
  int kills = 0, runs = 0;
  std::set<std::pair<std::size_t, bool>> states;  // (new scans published, cleared) at kills
  while (runs < 60) {
    ++runs;
    const auto before = Record(dir.Sub("a"), file);
    auto child = testing::StartCli(args(dir.Sub("a")));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    bool exited = false;
    while (std::chrono::steady_clock::now() < deadline) {
      const auto now = Record(dir.Sub("a"), file);
      if (now && before && EncodeSourceProgress(*now) != EncodeSourceProgress(*before)) break;
      if ((exited = testing::HasExited(child->pid()))) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (!exited) {
      std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 50));
      child->Kill(SIGKILL);
    }
    const int code = child->Wait();
    if (code != 128 + SIGKILL) {
      ASSERT_EQ(code, 0) << "run " << runs;
      break;
    }
    ++kills;
    const auto record = Record(dir.Sub("a"), file);
    ASSERT_TRUE(record.has_value());
    if (record->done) break;  // the kill landed after the final commit
    EXPECT_EQ(record->replacing.size(), 2u) << "the plan of the replace was lost";
    states.insert({record->scans.size(), record->replace_cleared});
    // The old ids are never handed to another scan meanwhile.
    for (const auto& scan : Info(dir.Sub("a"))["scans"])
      EXPECT_LT(scan["id"].get<int>(), 3) << scan.dump();
  }
  ASSERT_GE(kills, 2);
  std::printf("%d SIGKILLs over %d runs, %zu distinct states\n", kills, runs, states.size());
  // Finished before, or now; a finished replace run once more is a replace again: rerun without.
  const auto finished = Cli({"ingest", dir.Sub("a"), file, "--tile", "16", "--memory", "16M"});
  ASSERT_EQ(finished.exit_code, 0) << finished.err;
  const std::string difference = testing::FirstDifference(
      testing::DumpTilesAndMeta(dir.Sub("a")), testing::DumpTilesAndMeta(dir.Sub("reference")));
  EXPECT_TRUE(difference.empty()) << difference;
  const auto scans = Info(dir.Sub("a"))["scans"];
  ASSERT_EQ(scans.size(), 3u);
  EXPECT_EQ(scans[0]["name"], "site-0");
  EXPECT_EQ(scans[1]["id"], 1);
  EXPECT_EQ(scans[1]["name"], "site-1");
  EXPECT_EQ(Cli({"verify", dir.Sub("a")}).exit_code, 0);
}

TEST(IngestLedgerCli, InterruptedStandardInputSaysItCannotResumeAndLeavesNoHalfScan) {
  TempDir dir;
  const std::string archive = dir.Sub("a");
  const PtxScanSpec second = Spec(300, 100, 2);
  const std::string first_text = PtxOf(Spec(40, 30, 1)), second_text = PtxOf(second);
  // All of the second scan but its last 8 columns (well under a pipe's 64 KiB).
  std::size_t cut = second_text.size();
  for (std::uint32_t line = 0; line < 8 * second.rows; ++line)
    cut = second_text.rfind('\n', cut - 1);
  ++cut;
  testing::Pipe input, errors;
  auto child = testing::StartCli({"ingest", archive, "-", "--tile", "16"}, &input, &errors);
  const auto old_pipe = ::signal(SIGPIPE, SIG_IGN);
  ASSERT_TRUE(input.WriteString(first_text + second_text.substr(0, cut)));
  // SIGINT once the first scan is published and the second has committed bands.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < deadline) {
    const auto record = Record(archive, "-");
    if (record && record->scans.size() == 1 && record->in_scan) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(Record(archive, "-").has_value()) << "no band of the second scan was committed";
  child->Kill(SIGINT);
  // The read stage sees the interrupt when its read returns.
  (void)input.WriteString(second_text.substr(cut));
  input.CloseWrite();
  const std::string err = errors.ReadAll();
  ::signal(SIGPIPE, old_pipe);
  EXPECT_EQ(child->Wait(), 130) << err;
  EXPECT_NE(err.find("standard input cannot be resumed: its finished scan(s) 0"), std::string::npos)
      << err;
  EXPECT_NE(err.find("the scan in progress was removed"), std::string::npos) << err;
  // Whole scans only: each visible scan has all its points, no tiles of any other remain.
  const auto scans = Info(archive)["scans"];
  ASSERT_GE(scans.size(), 1u);
  EXPECT_EQ(scans[0]["points"], 40 * 30);
  if (scans.size() == 2) {  // the second finished before the interrupt was seen
    EXPECT_EQ(scans[1]["points"], 300 * 100);
  }
  std::set<std::uint32_t> visible;
  for (const auto& scan : scans)
    visible.insert(scan["id"].get<std::uint32_t>());
  EXPECT_EQ(ScansWithTiles(archive), visible);
  EXPECT_FALSE(Record(archive, "-").has_value());
}

}  // namespace
}  // namespace asbuilt
