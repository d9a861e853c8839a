// Ingest says what it kept and the counts reconcile exactly (issue 18 item 5): records read =
// points stored + the invalid ones by reason, in ingest's output and in `info --json`.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::TempDir;

// records == points + Σ invalid, for every scan of `archive`; returns the scans.
nlohmann::json ExpectReconciled(const std::string& archive) {
  const auto info = Cli({"info", archive, "--json"});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  const auto j = nlohmann::json::parse(info.out);
  for (const auto& scan : j["scans"]) {
    std::uint64_t invalid = 0;
    for (const auto& [reason, count] : scan["invalid"].items())
      invalid += count.get<std::uint64_t>();
    EXPECT_GT(scan["records"].get<std::uint64_t>(), 0u);
    EXPECT_EQ(scan["records"].get<std::uint64_t>(), scan["points"].get<std::uint64_t>() + invalid)
        << scan.dump();
  }
  return j["scans"];
}

TEST(IngestCounts, APtxCountsEveryCellAsARecordAndItsMissingReturnsAsInvalid) {
  TempDir dir;
  // A floor under an open sky: the upper half of the rays return nothing.
  std::ofstream(dir.Sub("floor.json")) << R"({"name": "floor", "scanner": {"grid": [256, 128],
    "max_range_m": 30}, "stations": [{"position": [0, 0, 1.5]}],
    "objects": [{"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "albedo": 0.4}]})";
  ASSERT_EQ(
      Cli({"simulate", "--scene", dir.Sub("floor.json"), "-o", dir.Sub("s.ptx"), "-q"}).exit_code,
      0);
  const auto ingest = Cli({"ingest", dir.Sub("a"), dir.Sub("s.ptx"), "--progress", "none"});
  ASSERT_EQ(ingest.exit_code, 0) << ingest.err;
  EXPECT_NE(ingest.out.find("32768 records read"), std::string::npos) << ingest.out;
  const auto scans = ExpectReconciled(dir.Sub("a"));
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0]["records"], 256u * 128u) << scans[0].dump();
  EXPECT_EQ(scans[0]["invalid"]["no return"], scans[0]["no_return"]);
  EXPECT_GT(scans[0]["no_return"].get<int>(), 0);  // the sky
}

TEST(IngestCounts, RealE57AndPcdFilesReconcile) {
  const std::string data = std::string(ASBUILT_SHARED_DATA_DIR) + "/real";
  if (!std::filesystem::exists(data)) GTEST_SKIP() << data << " is absent";
  TempDir dir;
  for (const char* file : {"e57/bunnyDouble.e57", "e57/A_B.e57", "pcd/room_scan1.pcd",
                           "pcd/table_scene_mug_stereo_textured.pcd"}) {
    const std::string archive = dir.Sub(std::filesystem::path(file).stem().string());
    const auto ingest = Cli({"ingest", archive, data + "/" + file, "--progress", "none"});
    ASSERT_EQ(ingest.exit_code, 0) << file << ": " << ingest.err;
    EXPECT_NE(ingest.out.find("records read"), std::string::npos) << ingest.out;
    ExpectReconciled(archive);
  }
  // Every point of these files is stored: 30,571 of the E57 bunny, 112,586 of the room scan.
  const auto bunny = Cli({"info", dir.Sub("bunnyDouble"), "--json"});
  EXPECT_EQ(nlohmann::json::parse(bunny.out)["scans"][0]["points"], 30571u);
  const auto room = Cli({"info", dir.Sub("room_scan1"), "--json"});
  EXPECT_EQ(nlohmann::json::parse(room.out)["scans"][0]["points"], 112586u);
}

}  // namespace
}  // namespace asbuilt
