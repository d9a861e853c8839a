#include "engine/ingest/ingest.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/archive/archive_verify.hpp"
#include "engine/points/point_export.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/ptx_fixture.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::PtxScanSpec;
using testing::TempDir;

const std::string kRealPtx = std::string(ASBUILT_SHARED_DATA_DIR) + "/real/ptx";

IngestOptions Options(const std::string& archive, std::vector<std::string> files,
                      std::uint32_t tile = 16) {
  IngestOptions options;
  options.archive = archive;
  options.files = std::move(files);
  options.tile_size = tile;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 64u << 20;
  return options;
}

std::vector<ScanInfo> Scans(const std::string& archive) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  return std::move(ReadScans(snapshot).value());
}

// Exported XYZ text of a scan, as parsed numbers: x y z intensity per point.
std::vector<std::array<double, 4>> Exported(const std::string& archive, const ScanInfo& scan,
                                            CoordinateFrame frame, const TempDir& dir) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  const std::string path = dir.Sub("out.xyz");
  auto written = ExportPoints(*store, scan, {PointFileFormat::kXyz, frame, path}, nullptr);
  EXPECT_TRUE(written.ok()) << written.status().ToString();
  std::ifstream in(path);
  std::vector<std::array<double, 4>> points;
  std::array<double, 4> p;
  // x y z intensity, then r g b for a coloured scan (point_file_writer.hpp).
  for (std::string line; std::getline(in, line);) {
    std::istringstream fields(line);
    if (fields >> p[0] >> p[1] >> p[2] >> p[3]) points.push_back(p);
  }
  return points;
}

TEST(Ingest, RoundTripKeepsEveryPointWithinTheQuantumAndTheLattice) {
  TempDir dir;
  PtxScanSpec spec;
  spec.columns = 50;  // bands of 16 with a narrower last band
  spec.rows = 37;
  spec.colour = true;
  testing::WritePtxFile(dir.Sub("scan.ptx"), {spec});
  auto report = Ingest(Options(dir.Sub("a"), {dir.Sub("scan.ptx")}), nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  const auto scans = Scans(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].name, "scan-0");
  EXPECT_EQ(scans[0].columns, 50u);
  EXPECT_EQ(scans[0].rows, 37u);
  EXPECT_TRUE(scans[0].has_colour);

  const auto source = testing::MakePtxPoints(spec);
  std::vector<testing::PtxPoint> returned;
  for (const auto& p : source)
    if (p.returned) returned.push_back(p);
  EXPECT_EQ(scans[0].stats.points, returned.size());
  EXPECT_EQ(scans[0].stats.no_return, source.size() - returned.size());
  const auto exported = Exported(dir.Sub("a"), scans[0], CoordinateFrame::kScanner, dir);
  ASSERT_EQ(exported.size(), returned.size());
  for (std::size_t i = 0; i < returned.size(); ++i) {
    // Source text has 6 decimals; storage rounds to 0.1 mm, export prints 5 decimals.
    EXPECT_NEAR(exported[i][0], returned[i].x, 0.5e-4 + 1e-5) << i;
    EXPECT_NEAR(exported[i][1], returned[i].y, 0.5e-4 + 1e-5) << i;
    EXPECT_NEAR(exported[i][2], returned[i].z, 0.5e-4 + 1e-5) << i;
    EXPECT_NEAR(exported[i][3], returned[i].intensity, 1e-5) << i;
  }
  auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
  const auto verified = VerifyArchive(*store);
  ASSERT_TRUE(verified.ok());
  EXPECT_TRUE(verified->ok());
  EXPECT_EQ(verified->points_checked, returned.size());
}

TEST(Ingest, TileSizeDoesNotChangeTheExportedPoints) {
  TempDir dir;
  PtxScanSpec spec;
  spec.columns = 70;
  spec.rows = 45;
  testing::WritePtxFile(dir.Sub("s.ptx"), {spec});
  std::vector<std::vector<std::array<double, 4>>> exports;
  for (std::uint32_t tile : {8u, 16u, 64u, 128u}) {
    const std::string archive = dir.Sub("a" + std::to_string(tile));
    ASSERT_TRUE(Ingest(Options(archive, {dir.Sub("s.ptx")}, tile), nullptr).ok());
    exports.push_back(Exported(archive, Scans(archive)[0], CoordinateFrame::kScanner, dir));
  }
  for (std::size_t i = 1; i < exports.size(); ++i)
    EXPECT_EQ(exports[i], exports[0]);
}

TEST(Ingest, RealMultiScanPtxGetsScansPosesAndWorldCoordinates) {
  if (!std::filesystem::exists(kRealPtx)) GTEST_SKIP() << kRealPtx << " is absent";
  TempDir dir;
  auto report = Ingest(Options(dir.Sub("a"), {kRealPtx + "/multiple-and-transform.ptx"}), nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  const auto scans = Scans(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 2u);
  EXPECT_EQ(scans[0].name, "multiple-and-transform-0");
  EXPECT_EQ(scans[1].name, "multiple-and-transform-1");
  EXPECT_EQ(scans[0].columns * scans[0].rows, 4u);
  EXPECT_EQ(scans[1].columns, 4u);
  // First scan: z scaled by 2 and translated by (600000, 800000, 400).
  EXPECT_DOUBLE_EQ(scans[0].pose[3], 600000.0);
  EXPECT_DOUBLE_EQ(scans[0].pose[10], 2.0);
  const auto world = Exported(dir.Sub("a"), scans[0], CoordinateFrame::kWorld, dir);
  ASSERT_EQ(world.size(), 4u);
  EXPECT_NEAR(world[0][0], 637012.24, 1e-4);
  EXPECT_NEAR(world[0][1], 849028.31, 1e-4);
  EXPECT_NEAR(world[0][2], 431.66, 1e-4);  // 2 * 15.83 + 400
  // The second scan is already in world coordinates: the same four points.
  const auto second = Exported(dir.Sub("a"), scans[1], CoordinateFrame::kWorld, dir);
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(second[i][k], world[i][k], 1e-4);
}

TEST(Ingest, RealPtxFixturesIngestWithDeclaredCounts) {
  if (!std::filesystem::exists(kRealPtx)) GTEST_SKIP() << kRealPtx << " is absent";
  TempDir dir;
  auto report = Ingest(
      Options(dir.Sub("a"), {kRealPtx + "/1.2-with-color.ptx", kRealPtx + "/complex-transform.ptx",
                             kRealPtx + "/no-color.ptx"}),
      nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  const auto scans = Scans(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 3u);
  EXPECT_EQ(scans[0].columns, 15u);
  EXPECT_EQ(scans[0].rows, 71u);
  EXPECT_EQ(scans[0].stats.points, 15u * 71u);
  EXPECT_TRUE(scans[0].has_colour);
  EXPECT_EQ(scans[1].stats.points + scans[1].stats.no_return, 12u);
  EXPECT_EQ(scans[1].stats.no_return, 8u);  // 0 0 0 lines
  EXPECT_NEAR(scans[1].pose[3], -3.028748, 1e-12);
  EXPECT_FALSE(scans[2].has_colour);
}

TEST(Ingest, FinishedFileIsSkippedUnlessReplaced) {
  TempDir dir;
  testing::WritePtxFile(dir.Sub("s.ptx"), {PtxScanSpec{}});
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), {dir.Sub("s.ptx")}), nullptr).ok());
  auto again = Ingest(Options(dir.Sub("a"), {dir.Sub("s.ptx")}), nullptr);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->files[0].skipped);
  EXPECT_EQ(Scans(dir.Sub("a")).size(), 1u);
  auto options = Options(dir.Sub("a"), {dir.Sub("s.ptx")});
  options.replace = true;
  auto replaced = Ingest(options, nullptr);
  ASSERT_TRUE(replaced.ok());
  EXPECT_FALSE(replaced->files[0].skipped);
  const auto scans = Scans(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 1u);  // the new scan replaces the old one, under its id and name
  EXPECT_EQ(scans[0].id, 0u);
  EXPECT_EQ(scans[0].name, "s-0");
}

TEST(Ingest, BadInputLeavesEarlierScansAndNoPartialScan) {
  TempDir dir;
  testing::WritePtxFile(dir.Sub("good.ptx"), {PtxScanSpec{}});
  ASSERT_TRUE(Ingest(Options(dir.Sub("a"), {dir.Sub("good.ptx")}), nullptr).ok());
  PtxScanSpec big;
  big.columns = 60;
  big.rows = 20;
  const std::string good_text = testing::PtxText(big, testing::MakePtxPoints(big));
  struct Case {
    std::string name, text, expected;
  };
  const Case cases[] = {
      {"truncated", good_text.substr(0, good_text.rfind('\n', good_text.size() * 3 / 4) + 1),
       "file ends after"},
      {"cut-line", good_text.substr(0, good_text.size() * 3 / 4), "numbers, this one"},
      {"bad-token",
       good_text.substr(0, good_text.size() / 2) + "1 2 oops 0.5\n" +
           good_text.substr(good_text.size() / 2),
       "is not a number"},
      {"nan", good_text.substr(0, good_text.size() * 2 / 3) + "1 2 nan 0.5\n", "non-finite"},
      {"header", "60\n20\n0 0\n", "line 3"},
      {"empty", "", "is empty"},
      {"blank", "\n\n", "is empty"},
      {"garbage", std::string("60\n20\n") + std::string(4096, '\x01'), "line 3"},
  };
  for (const Case& c : cases) {
    const std::string path = dir.Sub(c.name + ".ptx");
    std::ofstream(path, std::ios::binary) << c.text;
    auto report = Ingest(Options(dir.Sub("a"), {path}), nullptr);
    ASSERT_FALSE(report.ok()) << c.name;
    EXPECT_TRUE(report.status().code() == StatusCode::kBadInput ||
                report.status().code() == StatusCode::kUnsupported)
        << c.name << ": " << report.status().ToString();
    EXPECT_NE(report.status().message().find(c.name + ".ptx"), std::string::npos)
        << report.status().message();
    EXPECT_NE(report.status().message().find(c.expected), std::string::npos)
        << c.name << ": " << report.status().message();
    const auto scans = Scans(dir.Sub("a"));
    ASSERT_EQ(scans.size(), 1u) << c.name;
    auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
    std::uint64_t tiles = 0;
    auto snapshot = std::move(store->Snapshot().value());
    ASSERT_TRUE(snapshot
                    .ForEach(Db::kTiles, {},
                             [&](auto, auto) {
                               ++tiles;
                               return Status::Ok();
                             })
                    .ok());
    EXPECT_EQ(tiles, 6u) << c.name
                         << ": tiles of the bad file were left behind";  // 40 x 30 in tiles of 16
    const auto verified = VerifyArchive(*store);
    EXPECT_TRUE(verified.ok() && verified->ok()) << c.name;
  }
}

TEST(Ingest, CancelledIngestResumesToTheSameArchive) {
  TempDir dir;
  PtxScanSpec first, second;
  first.columns = 90;
  first.rows = 40;
  second.columns = 33;
  second.rows = 50;
  second.seed = 9;
  testing::WritePtxFile(dir.Sub("two.ptx"), {first, second});
  ASSERT_TRUE(Ingest(Options(dir.Sub("reference"), {dir.Sub("two.ptx")}), nullptr).ok());

  // Cancel from the start: nothing is read, the call says so, a rerun does the work.
  std::atomic<bool> cancel{true};
  auto cancelled = Ingest(Options(dir.Sub("a"), {dir.Sub("two.ptx")}), &cancel);
  ASSERT_FALSE(cancelled.ok());
  EXPECT_EQ(cancelled.status().code(), StatusCode::kCancelled);
  auto resumed = Ingest(Options(dir.Sub("a"), {dir.Sub("two.ptx")}), nullptr);
  ASSERT_TRUE(resumed.ok()) << resumed.status().ToString();

  EXPECT_EQ(testing::DumpDatabase(dir.Sub("a"), Db::kTiles),
            testing::DumpDatabase(dir.Sub("reference"), Db::kTiles));
}

}  // namespace
}  // namespace asbuilt
