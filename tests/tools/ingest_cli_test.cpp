// `asbuilt ingest` as a user runs it: resume after SIGKILL and SIGINT (PTX and multi-scan E57),
// bad input, E57 images and LAS origins in the output and in `info`, export.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <thread>

#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/e57_writer.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::RunCommand;
using testing::TempDir;

using testing::Cli;

using testing::HasExited;
using testing::StartCli;

// The two archives hold the same entries; names the first that differs.
void ExpectSameEntries(const testing::ArchiveEntries& got, const testing::ArchiveEntries& want) {
  const std::string difference = testing::FirstDifference(got, want);
  EXPECT_TRUE(difference.empty()) << difference;
}

// Every tile (key and stored bytes) and every meta record of an archive.
testing::ArchiveEntries Dump(const std::string& archive) {
  return testing::DumpTilesAndMeta(archive);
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
    if (code == 128 + SIGKILL) {
      ++kills;
    } else {
      ASSERT_EQ(code, 0) << "run " << runs;
    }
    const auto offset = ResumeOffset(dir.Sub("a"), ptx);
    if (!offset) {
      // The run finished (or the kill landed after its final commit) before enough resume
      // points were seen, as happens on a loaded machine: start the archive over and go on.
      if (resume_offsets.size() >= 2) break;
      std::filesystem::remove_all(dir.Sub("a"));
      last_offset = 0;
      continue;
    }
    resume_offsets.insert(*offset);
    last_offset = *offset;
    if (resume_offsets.size() >= 4) break;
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
  // Nothing was committed before the bad line: the archive this ingest created is not left.
  EXPECT_FALSE(std::filesystem::exists(dir.Sub("a")));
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

// The ledger record of `source`, as stored (changes with every commit of the file's ingest).
std::optional<std::string> LedgerRecord(const std::string& archive, const std::string& source) {
  auto store = OpenArchive(archive, {.read_only = true});
  if (!store.ok()) return std::nullopt;
  auto snapshot = (*store)->Snapshot();
  if (!snapshot.ok()) return std::nullopt;
  auto blob = snapshot->Get(
      Db::kLedger, LedgerKey(std::filesystem::absolute(source).lexically_normal().string()));
  if (!blob.ok() || !*blob) return std::nullopt;
  return std::string((*blob)->begin(), (*blob)->end());
}

// Three structured scans (column-major, row-major, shuffled cells) of 800 x 600 with poses.
void WriteThreeScanE57(const std::string& path) {
  std::vector<testing::E57TestScan> scans;
  for (int s = 0; s < 3; ++s) {
    testing::E57TestScan scan;
    scan.name = "station " + std::to_string(s);
    scan.columns = 800;
    scan.rows = 600;
    scan.invalid_state = true;
    scan.translation = {10.0 * s, -3.0 * s, 1.5};
    scan.rotation = {std::cos(0.3 * s), 0, 0, std::sin(0.3 * s)};
    scan.records = 800 * 600;
    scan.point = [s](std::uint64_t i) {
      std::uint64_t c = i / 600, r = i % 600;
      if (s == 1) {
        c = i % 800;
        r = i / 800;
      } else if (s == 2) {
        const std::uint64_t k = (i * 7919) % 480000;  // a permutation of the cells
        c = k / 600;
        r = k % 600;
      }
      testing::E57TestPoint p;
      const double azimuth = 0.002 * static_cast<double>(c), elevation = 0.8 - 0.0025 * r;
      const double range = 4 + std::sin(0.05 * static_cast<double>(c + r));
      p.a = range * std::cos(elevation) * std::cos(azimuth);
      p.b = range * std::cos(elevation) * std::sin(azimuth);
      p.c = range * std::sin(elevation);
      p.intensity = static_cast<double>((c * 3 + r) % 4096);
      p.column = static_cast<std::int64_t>(c);
      p.row = static_cast<std::int64_t>(r);
      p.invalid = (c + r) % 23 == 0 ? 1 : 0;
      return p;
    };
    scans.push_back(std::move(scan));
  }
  testing::WriteE57File(path, scans);
}

TEST(IngestCli, E57SigkillAtRandomMomentsThenRerunGivesTheUninterruptedArchive) {
  TempDir dir;
  const std::string e57 = dir.Sub("site.e57");
  WriteThreeScanE57(e57);
  // 4 MiB of the 16 MiB budget holds a band of 16 columns but not an 800 x 600 grid: the scans
  // stream band by band (column bands, row bands, spilled groups), committing as they go.
  auto args = [&](const std::string& archive) {
    return std::vector<std::string>{"ingest",   archive, e57,         "--tile", "16",
                                    "--memory", "16M",   "--threads", "2"};
  };
  const auto reference = Cli(args(dir.Sub("reference")));
  ASSERT_EQ(reference.exit_code, 0) << reference.err;
  EXPECT_NE(reference.out.find("lattice kept (column bands)"), std::string::npos) << reference.out;
  EXPECT_NE(reference.out.find("lattice kept (row bands)"), std::string::npos) << reference.out;
  EXPECT_NE(reference.out.find("lattice kept (spilled)"), std::string::npos) << reference.out;

  std::mt19937 rng(57);
  int kills = 0, runs = 0;
  std::set<std::string> resume_points;
  std::optional<std::string> last;
  while (runs < 100) {
    ++runs;
    auto child = StartCli(args(dir.Sub("a")));
    bool exited = false;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (std::chrono::steady_clock::now() < deadline) {
      const auto record = LedgerRecord(dir.Sub("a"), e57);
      if (record && record != last) break;
      if (HasExited(child->pid())) {
        exited = true;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (!exited) {
      std::this_thread::sleep_for(std::chrono::milliseconds(rng() % 60));
      child->Kill(SIGKILL);
    }
    const int code = child->Wait();
    if (code != 128 + SIGKILL) {
      ASSERT_EQ(code, 0) << "run " << runs;
      break;
    }
    ++kills;
    last = LedgerRecord(dir.Sub("a"), e57);
    if (!last) continue;
    auto progress =
        DecodeSourceProgress({reinterpret_cast<const std::uint8_t*>(last->data()), last->size()});
    ASSERT_TRUE(progress.ok());
    if (progress->done) break;  // the kill landed after the final commit
    resume_points.insert(*last);
  }
  ASSERT_GE(kills, 2);
  EXPECT_GE(resume_points.size(), 2u);
  std::printf("%d SIGKILLs over %d runs, %zu distinct resume points\n", kills, runs,
              resume_points.size());
  const auto finished = Cli(args(dir.Sub("a")));
  ASSERT_EQ(finished.exit_code, 0) << finished.err;
  ExpectSameEntries(Dump(dir.Sub("a")), Dump(dir.Sub("reference")));
  const auto verify = Cli({"verify", dir.Sub("a")});
  EXPECT_EQ(verify.exit_code, 0) << verify.err;
  const auto again = Cli(args(dir.Sub("a")));  // finished: a no-op
  EXPECT_NE(again.out.find("already ingested"), std::string::npos) << again.out;
}

TEST(IngestCli, E57ImagesAndLasOriginAreReportedAndInfoListsTheImages) {
  TempDir dir;
  testing::E57TestScan scan;
  scan.name = "hall";
  scan.records = 2000;
  scan.point = [](std::uint64_t i) {
    testing::E57TestPoint p;
    p.a = 3 + 0.001 * static_cast<double>(i);
    p.b = 0.002 * static_cast<double>(i % 40);
    p.c = 0.002 * static_cast<double>(i / 40);
    return p;
  };
  testing::WriteE57File(dir.Sub("hall.e57"), {scan},
                        {{"panorama", "spherical", "jpeg", "", 8000, 4000, std::string(777, 'x')}});
  const auto ingested = Cli({"ingest", dir.Sub("a"), dir.Sub("hall.e57")});
  ASSERT_EQ(ingested.exit_code, 0) << ingested.err;
  EXPECT_NE(ingested.out.find("E57 scan 'hall', unstructured, binned around its pose"),
            std::string::npos)
      << ingested.out;
  EXPECT_NE(ingested.out.find("image 'panorama', spherical 8000 x 4000 jpeg, 777 bytes"),
            std::string::npos)
      << ingested.out;
  const auto info = Cli({"info", dir.Sub("a")});
  ASSERT_EQ(info.exit_code, 0);
  EXPECT_NE(info.out.find("source scan 'hall'"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("image 'panorama': spherical 8000 x 4000 jpeg"), std::string::npos)
      << info.out;
  const auto json = nlohmann::json::parse(Cli({"info", dir.Sub("a"), "--json"}).out);
  ASSERT_EQ(json["scans"].size(), 1u);
  EXPECT_EQ(json["scans"][0]["source_name"], "hall");
  EXPECT_EQ(json["scans"][0]["images"][0]["name"], "panorama");
  EXPECT_EQ(json["scans"][0]["images"][0]["bytes"], 777);

  // A damaged page: exit 2, one line naming the file and the page; nothing new in the archive.
  std::string bytes;
  {
    std::ifstream in(dir.Sub("hall.e57"), std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  bytes[1024 + 300] ^= 0x40;
  std::ofstream(dir.Sub("bad.e57"), std::ios::binary) << bytes;
  const auto bad = Cli({"ingest", dir.Sub("a"), dir.Sub("bad.e57")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  EXPECT_NE(bad.err.find("bad.e57: page 1 (bytes 1024..2047): checksum mismatch"),
            std::string::npos)
      << bad.err;
  EXPECT_EQ(nlohmann::json::parse(Cli({"info", dir.Sub("a"), "--json"}).out)["scans"].size(), 1u);

  // LAS (1.2, format 0, three points) binned around its bounding-box centre; LAZ refused.
  std::string las(227, '\0');
  auto put = [&](std::size_t at, const void* v, std::size_t n) { std::memcpy(&las[at], v, n); };
  std::memcpy(las.data(), "LASF", 4);
  las[24] = 1;
  las[25] = 2;
  const std::uint16_t header_size = 227, length = 20;
  const std::uint32_t offset = 227, count = 3;
  put(94, &header_size, 2);
  put(96, &offset, 4);
  put(105, &length, 2);
  put(107, &count, 4);
  const double scale = 0.001, bounds[6] = {12, 10, 22, 20, 3, 1};
  for (int k = 0; k < 3; ++k)
    put(131 + 8 * static_cast<std::size_t>(k), &scale, 8);
  for (int i = 0; i < 6; ++i)
    put(179 + 8 * static_cast<std::size_t>(i), &bounds[i], 8);
  const std::int32_t points[3][3] = {
      {10000, 20000, 1000}, {12000, 20000, 1000}, {10000, 22000, 3000}};
  for (const auto& p : points) {
    std::string record(20, '\0');
    std::memcpy(record.data(), p, 12);
    las += record;
  }
  ASSERT_EQ(las.size(), 227u + 60u);
  std::ofstream(dir.Sub("site.las"), std::ios::binary) << las;
  const auto ingested_las = Cli({"ingest", dir.Sub("b"), dir.Sub("site.las")});
  ASSERT_EQ(ingested_las.exit_code, 0) << ingested_las.err;
  EXPECT_NE(ingested_las.out.find("LAS has no scanner position: points binned around the centre of "
                                  "the header's bounding box (11.0000, 21.0000, 2.0000)"),
            std::string::npos)
      << ingested_las.out;
  las[104] = static_cast<char>(0x80);
  std::ofstream(dir.Sub("site.laz"), std::ios::binary) << las;
  const auto laz = Cli({"ingest", dir.Sub("b"), dir.Sub("site.laz")});
  EXPECT_EQ(laz.exit_code, 2);
  EXPECT_NE(laz.err.find("LAZ must be decompressed first"), std::string::npos) << laz.err;
}

// PCD fields beyond x y z intensity are kept as attributes (a COUNT of 3 as three components),
// padding is not and is said so; `info` lists them with their types (text and --json) and
// `export-points` writes them back as PCD fields and PLY properties.
TEST(IngestCli, PcdAttributesAreListedByInfoAndExported) {
  TempDir dir;
  {
    std::ofstream pcd(dir.Sub("c.pcd"));
    pcd << "VERSION 0.7\nFIELDS x y z intensity curvature label n _\nSIZE 4 4 4 4 4 4 4 4\n"
           "TYPE F F F F F U F F\nCOUNT 1 1 1 1 1 1 3 1\nWIDTH 300\nHEIGHT 1\nPOINTS 300\n"
           "DATA ascii\n";
    for (int i = 0; i < 300; ++i)
      pcd << 4 + i % 12 << " " << 0.1 * (i / 12) << " " << 0.02 * (i % 5) << " 0.5 " << 0.01 * i
          << " " << 1000 + i << " 0 0 " << i % 2 << " 7\n";
  }
  const auto ingested = Cli({"ingest", dir.Sub("a"), dir.Sub("c.pcd")});
  ASSERT_EQ(ingested.exit_code, 0) << ingested.err;
  EXPECT_NE(ingested.out.find("3 attributes (layer attributes): curvature float32, label "
                              "uint32, n float32 x3"),
            std::string::npos)
      << ingested.out;
  EXPECT_NE(ingested.out.find("not kept: PCD field '_': padding"), std::string::npos)
      << ingested.out;
  const auto info = Cli({"info", dir.Sub("a")});
  EXPECT_NE(info.out.find("curvature float32, label uint32, n float32 x3"), std::string::npos)
      << info.out;
  const auto json = nlohmann::json::parse(Cli({"info", dir.Sub("a"), "--json"}).out);
  const auto& attributes = json["scans"][0]["attributes"];
  ASSERT_EQ(attributes.size(), 3u);
  EXPECT_EQ(attributes[1]["name"], "label");
  EXPECT_EQ(attributes[1]["type"], "uint32");
  EXPECT_EQ(attributes[2]["components"], 3);
  EXPECT_EQ(attributes[2]["source"], "PCD field 'n'");
  const auto pcd = Cli({"export-points", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("x.pcd")});
  ASSERT_EQ(pcd.exit_code, 0) << pcd.err;
  std::ifstream in(dir.Sub("x.pcd"));
  std::string header((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(header.find("FIELDS x y z intensity curvature label n\nSIZE 4 4 4 4 4 4 4\nTYPE F "
                        "F F F F U F\nCOUNT 1 1 1 1 1 1 3\n"),
            std::string::npos);
  const auto ply = Cli({"export-points", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("x.ply")});
  ASSERT_EQ(ply.exit_code, 0) << ply.err;
  // Exported and ingested again: the same attributes, the labels all there.
  const auto again = Cli({"ingest", dir.Sub("b"), dir.Sub("x.ply")});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_NE(again.out.find("curvature float32, label uint32, n_0 float32, n_1 float32, n_2 "
                           "float32"),
            std::string::npos)
      << again.out;
}

}  // namespace
}  // namespace asbuilt
