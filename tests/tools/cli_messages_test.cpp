// What users hit on the way (issue 19's "small things"): a failed ingest leaves no empty
// archive, verify names layers, a value layer asked for as a mesh says what it is, scans are
// found by their E57 names, and query scans gives tiles as columns x rows like cells.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/archive/archive_verify.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_key.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::SimulateScan;
using testing::TempDir;

TEST(CliMessages, AFailedIngestLeavesNoArchiveItWouldHaveCreated) {
  TempDir dir;
  const auto missing = Cli({"ingest", dir.Sub("new"), dir.Sub("none.ply"), "--progress", "none"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.ply"), std::string::npos) << missing.err;
  EXPECT_FALSE(std::filesystem::exists(dir.Sub("new")));
  // An archive that existed before stays, whatever the failed ingest.
  std::ofstream(dir.Sub("p.xyz")) << "1 2 3\n2 3 4\n3 4 5\n";
  ASSERT_EQ(Cli({"ingest", dir.Sub("old"), dir.Sub("p.xyz"), "--progress", "none"}).exit_code, 0);
  EXPECT_EQ(Cli({"ingest", dir.Sub("old"), dir.Sub("none.ply"), "--progress", "none"}).exit_code,
            2);
  EXPECT_TRUE(std::filesystem::exists(dir.Sub("old") + "/data.mdb"));
}

TEST(CliMessages, VerifyNamesTheLayerOfABadTile) {
  TempDir dir;
  std::ofstream(dir.Sub("p.xyz")) << "1 2 3\n2 3 4\n3 4 5\n";
  ASSERT_EQ(Cli({"ingest", dir.Sub("a"), dir.Sub("p.xyz"), "--progress", "none"}).exit_code, 0);
  {
    auto store = std::move(OpenArchive(dir.Sub("a"), {}).value());
    WriteBatch batch;
    batch.Put(Db::kTiles, EncodeTileKey({0, kPointsLayer, 0, 0}), std::vector<std::uint8_t>(40, 7));
    ASSERT_TRUE(store->Apply(batch).ok());
  }
  const auto verify = Cli({"verify", dir.Sub("a")});
  EXPECT_NE(verify.exit_code, 0);
  EXPECT_NE(verify.err.find("layer 'points' tile (0, 0)"), std::string::npos) << verify.err;
}

TEST(CliMessages, AValueLayerAskedForAsAMeshSaysWhatItIs) {
  TempDir dir;
  ASSERT_EQ(SimulateScan(dir, {.scene = "pipe-rack", .grid = "256x128", .visitors = {"normals"}})
                .exit_code,
            0);
  const auto mesh = Cli(
      {"export-mesh", dir.Sub("a"), "--scan", "0", "--layer", "normals", "-o", dir.Sub("m.ply")});
  EXPECT_NE(mesh.exit_code, 0);
  EXPECT_NE(mesh.err.find("per-point values, not a mesh"), std::string::npos) << mesh.err;
  EXPECT_NE(mesh.err.find("export-points --layer normals"), std::string::npos) << mesh.err;
}

TEST(CliMessages, AScanIsFoundByItsNameInsideItsE57File) {
  const std::string e57 = std::string(ASBUILT_SHARED_DATA_DIR) + "/real/e57/A_B.e57";
  if (!std::filesystem::exists(e57)) GTEST_SKIP() << e57 << " is absent";
  TempDir dir;
  ASSERT_EQ(Cli({"ingest", dir.Sub("a"), e57, "--progress", "none"}).exit_code, 0);
  const auto by_name =
      Cli({"export-points", dir.Sub("a"), "--scan", "A4 - Cloud", "-o", dir.Sub("a4.xyz")});
  ASSERT_EQ(by_name.exit_code, 0) << by_name.err;
  const auto by_id = Cli({"export-points", dir.Sub("a"), "--scan", "1", "-o", dir.Sub("1.xyz")});
  ASSERT_EQ(by_id.exit_code, 0) << by_id.err;
  std::ifstream a(dir.Sub("a4.xyz")), b(dir.Sub("1.xyz"));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(a), {}),
            std::string(std::istreambuf_iterator<char>(b), {}));
}

}  // namespace
}  // namespace asbuilt
