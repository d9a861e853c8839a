// No later ingest deletes a scan (issue 18 item 6): a changed file is refused, `--replace` keeps
// ids and names and deletes derived layers (engine/ingest/pipeline/source_replace.hpp), an
// interrupted replace finishes on a rerun, a killed standard-input ingest leaves no half scan.
#include "engine/ingest/pipeline/source_replace.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "engine/archive/archive_verify.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/tiles/layer_job_record.hpp"
#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "storage/layer_tile.hpp"
#include "storage/tile_key.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/e57_writer.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::PtxScanSpec;
using testing::TempDir;

IngestOptions Options(const std::string& archive, std::vector<std::string> files,
                      bool replace = false) {
  IngestOptions options;
  options.archive = archive;
  options.files = std::move(files);
  options.tile_size = 16;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  options.replace = replace;
  return options;
}

std::vector<ScanInfo> Scans(const std::string& archive) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  return std::move(ReadScans(*store).value());
}

// Tiles of `scan` per layer id.
std::map<std::uint16_t, int> TilesByLayer(const std::string& archive, std::uint32_t scan) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  std::map<std::uint16_t, int> layers;
  EXPECT_TRUE(snapshot
                  .ForEach(Db::kTiles, ScanKeyPrefix(scan),
                           [&](auto key, auto) {
                             ++layers[DecodeTileKey(key).value().layer];
                             return Status::Ok();
                           })
                  .ok());
  return layers;
}

// Ledger entries whose key starts with `prefix`.
int LedgerEntries(const std::string& archive, const std::string& prefix) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  int n = 0;
  const std::span<const std::uint8_t> bytes{reinterpret_cast<const std::uint8_t*>(prefix.data()),
                                            prefix.size()};
  EXPECT_TRUE(snapshot
                  .ForEach(Db::kLedger, bytes,
                           [&](auto, auto) {
                             ++n;
                             return Status::Ok();
                           })
                  .ok());
  return n;
}

// A derived layer `name` of scan `id` as a visitor writes it: a value tile at (0, 0) with one
// value per point and the job record, complete or (an interrupted job) not.
void AddLayer(const std::string& archive, std::uint32_t id, const std::string& name,
              bool complete) {
  auto store = std::move(OpenArchive(archive, {}).value());
  const ScanInfo scan = FindScan(ReadScans(*store).value(), std::to_string(id)).value();
  auto writer = std::move(
      LayerWriter::Begin(*store, scan, {{name, LayerKind::kValues, "test", "p=1"}}, {}).value());
  PointTile points;
  {
    auto reader = std::move(ScanReader::Open(*store, scan, {}).value());
    points = *reader->ReadPoints({0, 0}).value();
  }
  LayerTile tile;
  tile.header = {
      {id, writer->outputs()[0].layer.id, 0, 0}, points.header.width, points.header.height};
  tile.count = static_cast<std::uint32_t>(points.size());
  tile.channels.push_back({"v", 1, std::vector<float>(points.size(), 1.0f)});
  std::vector<std::vector<std::uint8_t>> blobs;
  blobs.push_back(EncodeLayerTile(tile).value());
  ASSERT_TRUE(writer->Put({0, 0}, std::move(blobs), points.size()).ok());
  ASSERT_TRUE((complete ? writer->Finish() : writer->Flush()).ok());
}

void Touch(const std::string& path) {
  std::filesystem::last_write_time(
      path, std::filesystem::last_write_time(path) + std::chrono::seconds(2));
}

PtxScanSpec Spec(std::uint32_t columns, std::uint32_t seed) {
  PtxScanSpec spec;
  spec.columns = columns;
  spec.rows = 20;
  spec.seed = seed;
  return spec;
}

TEST(SourceReplace, TouchedOrChangedFileIsRefusedNamingWhatChangedAndReplace) {
  TempDir dir;
  const std::string file = dir.Sub("site.ptx");
  testing::WritePtxFile(file, {Spec(30, 1), Spec(20, 2)});
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), {file}), nullptr).ok());
  AddLayer(dir.Sub("a"), 0, "normals", true);
  const auto before = testing::DumpTilesAndMeta(dir.Sub("a"));

  Touch(file);
  auto touched = Ingest(Options(dir.Sub("a"), {file}), nullptr);
  ASSERT_FALSE(touched.ok());
  EXPECT_EQ(touched.status().code(), StatusCode::kBadInput);
  const std::string message = touched.status().message();
  EXPECT_NE(message.find(file + ": changed since its ingest"), std::string::npos) << message;
  EXPECT_NE(message.find("modified "), std::string::npos) << message;
  EXPECT_EQ(message.find("size "), std::string::npos) << message;
  EXPECT_NE(message.find("scan(s) 0, 1 stay"), std::string::npos) << message;
  EXPECT_NE(message.find("--replace"), std::string::npos) << message;

  testing::WritePtxFile(file, {Spec(31, 1)});
  auto rewritten = Ingest(Options(dir.Sub("a"), {file}), nullptr);
  ASSERT_FALSE(rewritten.ok());
  EXPECT_NE(rewritten.status().message().find("size "), std::string::npos)
      << rewritten.status().message();
  EXPECT_NE(rewritten.status().message().find("--replace"), std::string::npos);
  // Nothing was deleted or added, the derived layer included.
  EXPECT_TRUE(testing::FirstDifference(testing::DumpTilesAndMeta(dir.Sub("a")), before).empty());
}

TEST(SourceReplace, ReplaceKeepsIdsAndNamesAndDeletesEveryDerivedLayer) {
  TempDir dir;
  const std::string other = dir.Sub("other.ptx"), file = dir.Sub("site.ptx");
  testing::WritePtxFile(other, {Spec(20, 9)});
  testing::WritePtxFile(file, {Spec(30, 1), Spec(20, 2)});
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), {other, file}), nullptr).ok());
  AddLayer(dir.Sub("a"), 0, "normals", true);  // of another file: stays
  AddLayer(dir.Sub("a"), 1, "normals", true);
  AddLayer(dir.Sub("a"), 1, "mesh", false);  // an interrupted job: its record and tile go too
  AddLayer(dir.Sub("a"), 2, "labels", true);

  testing::WritePtxFile(file, {Spec(40, 3), Spec(25, 4), Spec(18, 5)});
  auto replaced = Ingest(Options(dir.Sub("a"), {file}, true), nullptr);
  ASSERT_TRUE(replaced.ok()) << replaced.status().ToString();
  const auto& report = replaced->files[0].replaced;
  ASSERT_EQ(report.size(), 2u);
  EXPECT_EQ(report[0].id, 1u);
  EXPECT_EQ(report[0].name, "site-0");
  EXPECT_EQ(report[0].layers, (std::vector<std::string>{"normals", "mesh"}));
  EXPECT_TRUE(report[0].kept);
  EXPECT_EQ(report[1].id, 2u);
  EXPECT_EQ(report[1].layers, (std::vector<std::string>{"labels"}));
  EXPECT_TRUE(report[1].kept);

  const auto scans = Scans(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 4u);
  const std::pair<std::uint32_t, std::string> expected[] = {
      {0, "other-0"}, {1, "site-0"}, {2, "site-1"}, {3, "site-2"}};
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_EQ(scans[i].id, expected[i].first);
    EXPECT_EQ(scans[i].name, expected[i].second);
  }
  EXPECT_EQ(scans[1].columns, 40u);  // the new file's content under the old id
  EXPECT_EQ(scans[2].columns, 25u);
  for (std::uint32_t id : {1u, 2u, 3u}) {
    const auto layers = TilesByLayer(dir.Sub("a"), id);
    EXPECT_EQ(layers.size(), 1u) << "scan " << id << " kept a derived layer";
    EXPECT_EQ(layers.count(kPointsLayer), 1u);
    EXPECT_EQ(LedgerEntries(dir.Sub("a"), LayerJobScanPrefix(id)), 0) << id;
  }
  EXPECT_EQ(TilesByLayer(dir.Sub("a"), 0).size(), 2u);
  EXPECT_EQ(LedgerEntries(dir.Sub("a"), LayerJobScanPrefix(0)), 1);
  auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
  const auto verified = VerifyArchive(*store);
  EXPECT_TRUE(verified.ok() && verified->ok());
}

TEST(SourceReplace, FewerScansAfterReplaceDeletesTheRestAndTheirIdsAreNeverReused) {
  TempDir dir;
  const std::string file = dir.Sub("site.ptx");
  testing::WritePtxFile(file, {Spec(30, 1), Spec(20, 2), Spec(22, 3)});
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), {file}), nullptr).ok());
  AddLayer(dir.Sub("a"), 2, "smoothed", true);
  testing::WritePtxFile(file, {Spec(35, 4)});
  auto replaced = Ingest(Options(dir.Sub("a"), {file}, true), nullptr);
  ASSERT_TRUE(replaced.ok()) << replaced.status().ToString();
  const auto& report = replaced->files[0].replaced;
  ASSERT_EQ(report.size(), 3u);
  EXPECT_TRUE(report[0].kept);
  EXPECT_FALSE(report[1].kept);
  EXPECT_FALSE(report[2].kept);
  EXPECT_EQ(report[2].layers, (std::vector<std::string>{"smoothed"}));
  const auto scans = Scans(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].id, 0u);
  EXPECT_EQ(scans[0].name, "site-0");
  EXPECT_TRUE(TilesByLayer(dir.Sub("a"), 1).empty());
  EXPECT_TRUE(TilesByLayer(dir.Sub("a"), 2).empty());
  // Finished: the same file again is skipped; a new file gets an id past the deleted ones.
  auto again = Ingest(Options(dir.Sub("a"), {file}), nullptr);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->files[0].skipped);
  testing::WritePtxFile(dir.Sub("new.ptx"), {Spec(20, 6)});
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), {dir.Sub("new.ptx")}), nullptr).ok());
  EXPECT_EQ(Scans(dir.Sub("a")).back().id, 3u);
}

TEST(SourceReplace, BadInputDuringReplaceKeepsThePlanSoTheFixedFileKeepsTheIds) {
  TempDir dir;
  const std::string file = dir.Sub("site.ptx"), other = dir.Sub("other.ptx");
  testing::WritePtxFile(file, {Spec(30, 1), Spec(20, 2)});
  testing::WritePtxFile(other, {Spec(20, 9)});
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), {file, other}), nullptr).ok());
  // A bad new file: the old scans are gone, nothing new is published, the plan stays.
  std::ofstream(file, std::ios::binary) << "60\n20\n0 0\n";
  auto bad = Ingest(Options(dir.Sub("a"), {file}, true), nullptr);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.status().code(), StatusCode::kBadInput) << bad.status().ToString();
  ASSERT_EQ(Scans(dir.Sub("a")).size(), 1u);
  EXPECT_TRUE(TilesByLayer(dir.Sub("a"), 0).empty());
  // Without --replace the fixed file is refused (it changed); with it, the ids come back.
  testing::WritePtxFile(file, {Spec(33, 3), Spec(21, 4), Spec(19, 5)});
  auto refused = Ingest(Options(dir.Sub("a"), {file}), nullptr);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("--replace"), std::string::npos);
  auto fixed = Ingest(Options(dir.Sub("a"), {file}, true), nullptr);
  ASSERT_TRUE(fixed.ok()) << fixed.status().ToString();
  EXPECT_EQ(fixed->files[0].replaced.size(), 2u);
  const auto scans = Scans(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 4u);
  EXPECT_EQ(scans[0].id, 0u);
  EXPECT_EQ(scans[0].name, "site-0");
  EXPECT_EQ(scans[0].columns, 33u);
  EXPECT_EQ(scans[1].id, 1u);
  EXPECT_EQ(scans[1].name, "site-1");
  EXPECT_EQ(scans[2].id, 2u);
  EXPECT_EQ(scans[2].name, "other-0");
  EXPECT_EQ(scans[3].id, 3u);
  EXPECT_EQ(scans[3].name, "site-2");
}

// A structured E57 scan of `columns` x 12 cells (restartable: resumed scan by scan).
testing::E57TestScan E57Scan(std::uint32_t columns, double offset) {
  testing::E57TestScan scan;
  scan.name = "station " + std::to_string(columns);
  scan.columns = columns;
  scan.rows = 12;
  scan.records = columns * 12u;
  scan.point = [offset](std::uint64_t i) {
    testing::E57TestPoint p;
    const double azimuth = 0.01 * static_cast<double>(i / 12), elevation = 0.02 * (i % 12);
    const double range = 3 + offset + 0.01 * static_cast<double>(i % 7);
    p.a = range * std::cos(elevation) * std::cos(azimuth);
    p.b = range * std::cos(elevation) * std::sin(azimuth);
    p.c = range * std::sin(elevation);
    p.intensity = static_cast<double>(i % 4000);
    p.column = static_cast<std::int64_t>(i / 12);
    p.row = static_cast<std::int64_t>(i % 12);
    return p;
  };
  return scan;
}

// The source's record and its identity on disk now.
std::pair<SourceProgress, SourceProgress> RecordAndIdentity(TileStore& store,
                                                            const std::string& file) {
  const std::string path = std::filesystem::absolute(file).lexically_normal().string();
  SourceProgress recorded = ReadSourceProgress(store, path).value().value();
  struct stat st {};
  EXPECT_EQ(::stat(file.c_str(), &st), 0);
  SourceProgress identity;
  identity.path = path;
  identity.size = static_cast<std::uint64_t>(st.st_size);
  identity.mtime_ns =
      static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
  return {recorded, identity};
}

// The state a replace killed after its first new scan was published leaves, made from a finished
// replace: the second new scan half written (three tiles), the third not begun.
void KillAfterFirstNewScan(const std::string& archive, const std::string& file,
                           const std::vector<ReplacedScanReport>& replaced) {
  auto store = std::move(OpenArchive(archive, {}).value());
  auto [record, identity] = RecordAndIdentity(*store, file);
  ASSERT_EQ(record.scans.size(), 3u);
  WriteBatch batch;
  {
    auto snapshot = std::move(store->Snapshot().value());
    for (std::size_t s = 1; s < 3; ++s) {
      DeleteScanRecord(batch, record.scans[s]);
      int n = 0;
      ASSERT_TRUE(snapshot
                      .ForEach(Db::kTiles, ScanKeyPrefix(record.scans[s]),
                               [&](auto key, auto) {
                                 if (s == 2 || n++ >= 3) batch.Delete(Db::kTiles, key);
                                 return Status::Ok();
                               })
                      .ok());
    }
  }
  record.done = false;
  record.in_scan = true;
  record.scan_id = record.scans[1];
  record.next_scan_index = 1;
  record.scans.resize(1);
  for (const ReplacedScanReport& scan : replaced)
    record.replacing.push_back({scan.id, scan.name, scan.layers});
  record.replace_cleared = true;
  batch.Put(Db::kLedger, LedgerKey(record.path), EncodeSourceProgress(record));
  PutNextScanId(batch, record.scan_id + 1);  // the third new scan had not taken its id
  ASSERT_TRUE(store->Apply(batch).ok());
}

TEST(SourceReplace, InterruptedReplaceFinishesOnRerunKeepingTheIds) {
  TempDir dir;
  const std::string other = dir.Sub("other.ptx"), file = dir.Sub("site.e57");
  testing::WritePtxFile(other, {Spec(20, 9)});
  testing::WriteE57File(file, {E57Scan(30, 0), E57Scan(40, 1)});
  const std::vector<std::string> archives = {"reference", "cancelled", "begun", "midway"};
  for (const std::string& name : archives) {
    ASSERT_TRUE(Ingest(Options(dir.Sub(name), {other, file}), nullptr).ok());
    AddLayer(dir.Sub(name), 1, "normals", true);
  }
  testing::WriteE57File(file, {E57Scan(35, 2), E57Scan(25, 3), E57Scan(20, 4)});
  auto reference = Ingest(Options(dir.Sub("reference"), {file}, true), nullptr);
  ASSERT_TRUE(reference.ok()) << reference.status().ToString();
  const auto want = testing::DumpTilesAndMeta(dir.Sub("reference"));
  auto expect_reference = [&](const std::string& name) {
    const std::string difference =
        testing::FirstDifference(testing::DumpTilesAndMeta(dir.Sub(name)), want);
    EXPECT_TRUE(difference.empty()) << name << ": " << difference;
    const auto scans = Scans(dir.Sub(name));
    ASSERT_EQ(scans.size(), 4u) << name;
    for (std::uint32_t i = 0; i < 4; ++i)
      EXPECT_EQ(scans[i].id, i) << name;
    EXPECT_EQ(scans[1].name, "site-0");
    EXPECT_EQ(scans[2].name, "site-1");
    EXPECT_EQ(scans[3].name, "site-2");
  };

  // Cancelled at once: the old scans are gone, their plan is in the ledger; a plain rerun
  // finishes the replace under their ids and says what it replaced.
  std::atomic<bool> cancel{true};
  auto cancelled = Ingest(Options(dir.Sub("cancelled"), {file}, true), &cancel);
  ASSERT_EQ(cancelled.status().code(), StatusCode::kCancelled);
  EXPECT_EQ(Scans(dir.Sub("cancelled")).size(), 1u);
  auto finished = Ingest(Options(dir.Sub("cancelled"), {file}), nullptr);
  ASSERT_TRUE(finished.ok()) << finished.status().ToString();
  ASSERT_EQ(finished->files[0].replaced.size(), 2u);
  EXPECT_EQ(finished->files[0].replaced[0].layers, (std::vector<std::string>{"normals"}));
  expect_reference("cancelled");

  // Killed after the plan's transaction, before the old tiles went: the rerun deletes them first.
  {
    auto store = std::move(OpenArchive(dir.Sub("begun"), {}).value());
    const auto [record, identity] = RecordAndIdentity(*store, file);
    ASSERT_TRUE(BeginReplace(*store, record, identity).ok());
  }
  EXPECT_EQ(Scans(dir.Sub("begun")).size(), 1u);
  EXPECT_FALSE(TilesByLayer(dir.Sub("begun"), 1).empty());
  ASSERT_TRUE(Ingest(Options(dir.Sub("begun"), {file}, true), nullptr).ok());
  expect_reference("begun");

  // Killed with the first new scan published and the second half written: the rerun resumes
  // there, the second and third taking the plan's second id and a new one.
  ASSERT_TRUE(Ingest(Options(dir.Sub("midway"), {file}, true), nullptr).ok());
  KillAfterFirstNewScan(dir.Sub("midway"), file, reference->files[0].replaced);
  EXPECT_EQ(Scans(dir.Sub("midway")).size(), 2u);
  auto resumed = Ingest(Options(dir.Sub("midway"), {file}, true), nullptr);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();
  EXPECT_TRUE(resumed->files[0].resumed);
  EXPECT_EQ(resumed->files[0].scans.size(), 2u);
  expect_reference("midway");
}

TEST(SourceReplace, KilledStandardInputIngestLeavesNoHalfScanAndTheNextIngestDropsIt) {
  TempDir dir;
  testing::WritePtxFile(dir.Sub("s.ptx"), {Spec(30, 1)});
  testing::WritePtxFile(dir.Sub("t.ptx"), {Spec(30, 2)});
  const std::string archive = dir.Sub("a");
  ASSERT_TRUE(Ingest(Options(archive, {dir.Sub("s.ptx"), dir.Sub("t.ptx")}), nullptr).ok());
  {
    // As a standard-input ingest killed in its second scan leaves it: scan 0 published, scan 1
    // half written (tiles, no record), the ledger's record of "-" saying so.
    auto store = std::move(OpenArchive(archive, {}).value());
    auto [record, identity] = RecordAndIdentity(*store, dir.Sub("t.ptx"));
    WriteBatch batch;
    DeleteScanRecord(batch, 1);
    batch.Delete(Db::kLedger, LedgerKey(record.path));
    record.path = "-";
    record.done = false;
    record.in_scan = true;
    record.scan_id = 1;
    record.scans = {0};
    batch.Put(Db::kLedger, LedgerKey("-"), EncodeSourceProgress(record));
    ASSERT_TRUE(store->Apply(batch).ok());
  }
  ASSERT_FALSE(TilesByLayer(archive, 1).empty());
  testing::WritePtxFile(dir.Sub("u.ptx"), {Spec(25, 3)});
  ASSERT_TRUE(Ingest(Options(archive, {dir.Sub("u.ptx")}), nullptr).ok());
  EXPECT_TRUE(TilesByLayer(archive, 1).empty());
  EXPECT_EQ(LedgerEntries(archive, LedgerKey("-")), 0);
  const auto scans = Scans(archive);
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].id, 0u);
  EXPECT_EQ(scans[1].id, 2u);  // the half scan's id is not reused
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  const auto verified = VerifyArchive(*store);
  EXPECT_TRUE(verified.ok() && verified->ok());
}

}  // namespace
}  // namespace asbuilt
