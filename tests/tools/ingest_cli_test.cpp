// `asbuilt ingest` as a user runs it: resume after SIGKILL and SIGINT, bad input, export.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "engine/ingest/ingest_ledger.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::RunCommand;
using testing::TempDir;

testing::CommandResult Cli(std::vector<std::string> args) {
  args.insert(args.begin(), ASBUILT_CLI);
  return RunCommand(args);
}

// Starts the CLI with its output discarded; the caller kills or waits for it.
std::unique_ptr<testing::ChildProcess> StartCli(const std::vector<std::string>& args) {
  return std::make_unique<testing::ChildProcess>([args] {
    const int null = ::open("/dev/null", O_WRONLY);
    dup2(null, 1);
    dup2(null, 2);
    std::vector<char*> argv{const_cast<char*>(ASBUILT_CLI)};
    for (const std::string& arg : args)
      argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    return 127;
  });
}

using Entries = std::vector<std::pair<std::vector<std::uint8_t>, std::vector<std::uint8_t>>>;

// Every tile (key and stored bytes) and every meta record of an archive.
Entries Dump(const std::string& archive) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  std::vector<std::pair<std::vector<std::uint8_t>, std::vector<std::uint8_t>>> entries;
  for (Db db : {Db::kTiles, Db::kMeta}) {
    EXPECT_TRUE(snapshot
                    .ForEach(db, {},
                             [&](auto key, auto value) {
                               entries.emplace_back(
                                   std::vector<std::uint8_t>(key.begin(), key.end()),
                                   std::vector<std::uint8_t>(value.begin(), value.end()));
                               return Status::Ok();
                             })
                    .ok());
  }
  return entries;
}

// Names the first differing entry instead of printing megabytes of bytes.
void ExpectSameEntries(const Entries& got, const Entries& want) {
  EXPECT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < std::min(got.size(), want.size()); ++i) {
    if (got[i] == want[i]) continue;
    ADD_FAILURE() << "entry " << i << " differs (key of " << got[i].first.size()
                  << " bytes, values of " << got[i].second.size() << " and "
                  << want[i].second.size() << " bytes)";
    return;
  }
}

// True once the (unreaped) child has ended: it is then a zombie.
bool HasExited(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string pid_text, name, state;
  stat >> pid_text >> name >> state;
  return !stat || state == "Z";
}

// Where the ledger says an interrupted ingest of `source` resumes, if the archive has a record.
std::optional<std::uint64_t> ResumeOffset(const std::string& archive, const std::string& source) {
  auto store = OpenArchive(archive, {.read_only = true});
  if (!store.ok()) return std::nullopt;
  auto snapshot = (*store)->Snapshot();
  if (!snapshot.ok()) return std::nullopt;
  auto blob = snapshot->Get(
      Db::kLedger, LedgerKey(std::filesystem::absolute(source).lexically_normal().string()));
  if (!blob.ok() || !*blob) return std::nullopt;
  auto progress = DecodeSourceProgress(**blob);
  if (!progress.ok() || progress->done) return std::nullopt;
  return progress->offset;
}

void WriteLargePtx(const std::string& path) {
  testing::PtxScanSpec first, second;
  first.columns = 800;
  first.rows = 700;
  first.colour = true;
  second.columns = 150;
  second.rows = 300;
  second.seed = 5;
  second.pose = {0, -1, 0, 10, 1, 0, 0, 20, 0, 0, 1, 1.5, 0, 0, 0, 1};
  testing::WritePtxFile(path, {first, second});
}

TEST(IngestCli, SigkillAtRandomMomentsThenRerunGivesTheUninterruptedArchive) {
  TempDir dir;
  const std::string ptx = dir.Sub("site.ptx");
  WriteLargePtx(ptx);
  const std::vector<std::string> common = {ptx,   "--tile",    "16", "--memory",
                                           "16M", "--threads", "2"};
  auto args = [&](const std::string& archive) {
    std::vector<std::string> all = {"ingest", archive};
    all.insert(all.end(), common.begin(), common.end());
    return all;
  };
  const auto started = std::chrono::steady_clock::now();
  const auto reference = Cli(args(dir.Sub("reference")));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  const auto full_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
      std::chrono::steady_clock::now() - started);

  // Each run is killed at a random moment after it committed something new (watched through
  // the ledger from this process), so every kill lands mid-file, past a different resume point,
  // with work in flight that is lost and redone by the next run.
  std::mt19937 rng(2024);
  int kills = 0, runs = 0;
  std::set<std::uint64_t> resume_offsets;
  std::uint64_t last_offset = 0;
  while (runs < 100) {
    ++runs;
    auto child = StartCli(args(dir.Sub("a")));
    bool exited = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      const auto offset = ResumeOffset(dir.Sub("a"), ptx);
      if (offset && *offset > last_offset) break;
      if (HasExited(child->pid())) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (!exited) {
      std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 40));
      child->Kill(SIGKILL);
    }
    const int code = child->Wait();
    if (code != 128 + SIGKILL) {
      ASSERT_EQ(code, 0) << "run " << runs;
      break;
    }
    ++kills;
    const auto offset = ResumeOffset(dir.Sub("a"), ptx);
    if (!offset) break;  // the kill landed after the final commit
    resume_offsets.insert(*offset);
    last_offset = *offset;
  }
  // The writer commits every 100 ms or 2 MiB, so this ~0.3 s file has a handful of commit
  // points; each kill must have resumed from a different one.
  ASSERT_GE(kills, 2);
  EXPECT_GE(resume_offsets.size(), 2u);
  RecordProperty("kills", kills);
  std::printf(
      "%d SIGKILLs over %d runs, %zu distinct resume points (an uninterrupted run: %ld ms)\n",
      kills, runs, resume_offsets.size(), static_cast<long>(full_ms.count()));
  const auto finished = Cli(args(dir.Sub("a")));  // finished before, or finishes now
  ASSERT_EQ(finished.exit_code, 0) << finished.err;
  ExpectSameEntries(Dump(dir.Sub("a")), Dump(dir.Sub("reference")));
  const auto verify = Cli({"verify", dir.Sub("a")});
  EXPECT_EQ(verify.exit_code, 0) << verify.err;
}

TEST(IngestCli, SigintCommitsFinishedBandsAndRerunResumes) {
  TempDir dir;
  const std::string ptx = dir.Sub("site.ptx");
  WriteLargePtx(ptx);
  ASSERT_EQ(Cli({"ingest", dir.Sub("reference"), ptx, "--tile", "16"}).exit_code, 0);
  // SIGINT once the ledger shows a commit, so the interrupt lands mid-file after finished bands
  // (timing alone is not enough: under a sanitizer the first commit comes late).
  auto child = StartCli({"ingest", dir.Sub("a"), ptx, "--tile", "16", "--memory", "16M"});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  bool exited = false;
  while (std::chrono::steady_clock::now() < deadline) {
    const auto offset = ResumeOffset(dir.Sub("a"), ptx);
    if (offset && *offset > 0) break;
    if (HasExited(child->pid())) {
      exited = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (!exited) child->Kill(SIGINT);
  const int code = child->Wait();
  ASSERT_TRUE(code == 130 || code == 0) << code;
  const bool interrupted = code == 130;
  if (interrupted) {
    const auto offset = ResumeOffset(dir.Sub("a"), ptx);
    ASSERT_TRUE(offset.has_value()) << "an interrupted ingest left no resume record";
  }
  const auto rerun = Cli({"ingest", dir.Sub("a"), ptx, "--tile", "16"});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  if (interrupted) {
    EXPECT_NE(rerun.out.find("resumed"), std::string::npos) << rerun.out;
  }
  ExpectSameEntries(Dump(dir.Sub("a")), Dump(dir.Sub("reference")));
}

TEST(IngestCli, BadInputExitsTwoWithOneLineNamingFileAndLine) {
  TempDir dir;
  testing::PtxScanSpec spec;
  std::string text = testing::PtxText(spec, testing::MakePtxPoints(spec));
  text.replace(text.find('\n', 400) + 1, 0, "1.0 2.0 zz 0.5\n");
  std::ofstream(dir.Sub("bad.ptx")) << text;
  const auto result = Cli({"ingest", dir.Sub("a"), dir.Sub("bad.ptx")});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
  EXPECT_NE(result.err.find("bad.ptx: line "), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("'zz' is not a number"), std::string::npos) << result.err;
  const auto info = Cli({"info", dir.Sub("a"), "--json"});
  ASSERT_EQ(info.exit_code, 0);
  EXPECT_EQ(nlohmann::json::parse(info.out)["scans"].size(), 0u);
}

TEST(IngestCli, StandardInputIngestsAndExportsToStandardOutput) {
  TempDir dir;
  testing::PtxScanSpec spec;
  spec.columns = 20;
  spec.rows = 10;
  spec.no_return_fraction = 0;
  const std::string text = testing::PtxText(spec, testing::MakePtxPoints(spec));
  const auto ingested = RunCommand({ASBUILT_CLI, "ingest", dir.Sub("a"), "-"}, text);
  ASSERT_EQ(ingested.exit_code, 0) << ingested.err;
  const auto exported =
      Cli({"export-points", dir.Sub("a"), "--scan", "stdin-0", "-o", "-", "--format", "xyz"});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_EQ(std::count(exported.out.begin(), exported.out.end(), '\n'), 200);
}

}  // namespace
}  // namespace asbuilt
