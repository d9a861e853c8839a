// The asbuilt CLI as a user sees it: help, version, usage errors, exit codes, info and verify.
#include <gtest/gtest.h>
#include <lmdb.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::RunCommand;
using testing::TempDir;

using testing::Cli;

// An archive with one 40 x 20 scan in tiles of 16, every fifth cell without a return.
void WriteSampleArchive(const std::string& path) {
  StoreOptions create;
  create.create = true;
  auto store = std::move(OpenArchive(path, create).value());
  ScanInfo scan;
  scan.id = 0;
  scan.name = "sample-0";
  scan.columns = 40;
  scan.rows = 20;
  scan.tile_size = 16;
  WriteBatch batch;
  for (std::uint16_t row = 0; row < 2; ++row)
    for (std::uint16_t col = 0; col < 3; ++col) {
      PointTile tile;
      tile.header = {{0, kPointsLayer, row, col},
                     static_cast<std::uint16_t>(col < 2 ? 16 : 8),
                     static_cast<std::uint16_t>(row < 1 ? 16 : 4)};
      for (std::uint32_t cell = 0; cell < std::uint32_t{tile.header.width} * tile.header.height;
           ++cell) {
        if (cell % 5 == 0) {
          ++scan.stats.no_return;
          continue;
        }
        tile.cells.push_back(cell);
        tile.x.push_back(static_cast<std::int32_t>(cell));
        tile.y.push_back(1);
        tile.z.push_back(2);
        tile.intensity.push_back(1000);
        tile.flags.push_back(0);
        ++scan.stats.points;
      }
      batch.Put(Db::kTiles, EncodeTileKey(tile.header.key), *EncodePointTile(tile));
    }
  PutScan(batch, scan);
  ASSERT_TRUE(store->Apply(batch).ok());
}

TEST(Cli, HelpListsCommandsAndExitCodes) {
  const auto result = Cli({"--help"});
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE(result.out.find("info"), std::string::npos);
  EXPECT_NE(result.out.find("verify"), std::string::npos);
  EXPECT_NE(result.out.find("Exit codes"), std::string::npos);
}

TEST(Cli, EveryCommandHasHelpWithCommonOptions) {
  for (const char* command : {"info", "verify"}) {
    const auto result = Cli({command, "--help"});
    EXPECT_EQ(result.exit_code, 0) << command;
    for (const char* option : {"--threads", "--memory", "--progress", "--quiet"})
      EXPECT_NE(result.out.find(option), std::string::npos) << command << " lacks " << option;
  }
}

TEST(Cli, VersionPrintsVersion) {
  const auto result = Cli({"--version"});
  EXPECT_EQ(result.exit_code, 0);
  EXPECT_NE((result.out + result.err).find("asbuilt 0."), std::string::npos);
}

TEST(Cli, UnknownCommandOrOptionExitsOneWithOneLineHint) {
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"frobnicate"},
                                             {"info", "--no-such-option", "x"},
                                             {},
                                             {"info", "a", "--memory", "lots"}}) {
    const auto result = Cli(args);
    EXPECT_EQ(result.exit_code, 1);
    EXPECT_EQ(std::count(result.err.begin(), result.err.end(), '\n'), 1) << result.err;
    EXPECT_NE(result.err.find("asbuilt"), std::string::npos);
  }
}

TEST(Cli, MissingArchiveIsBadInput) {
  TempDir dir;
  const auto result = Cli({"info", dir.Sub("nothing")});
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("nothing"), std::string::npos);
}

// A job over row bands killed before its fold leaves ARCHIVE/bands: `info` names it and what to
// do (tools/cluster/README.md), in text and JSON; nothing is said without it.
TEST(Cli, InfoNamesTheBandStoresAnInterruptedJobLeft) {
  TempDir dir;
  const std::string archive = dir.Sub("a");
  WriteSampleArchive(archive);
  const auto clean = Cli({"info", archive, "--json"});
  ASSERT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_FALSE(nlohmann::json::parse(clean.out).contains("pending_band_stores"));
  std::filesystem::create_directories(archive + "/bands");
  WriteSampleArchive(archive + "/bands/2");  // any store: a worker's band store
  const auto text = Cli({"info", archive});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("1 band store(s) of an interrupted job"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("run the same job again to its end"), std::string::npos) << text.out;
  const auto json = Cli({"info", archive, "--json"});
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_EQ(nlohmann::json::parse(json.out)["pending_band_stores"],
            nlohmann::json::array({archive + "/bands/2"}));
}

TEST(Cli, InfoJsonDescribesScansLayersAndTotals) {
  TempDir dir;
  WriteSampleArchive(dir.Sub("a"));
  const auto result = Cli({"info", dir.Sub("a"), "--json"});
  ASSERT_EQ(result.exit_code, 0) << result.err;
  const auto json = nlohmann::json::parse(result.out);
  EXPECT_EQ(json["format_version"], kFormatVersion);
  // 800 cells in 6 tiles; in each tile every fifth cell, from the first, has no return.
  EXPECT_EQ(json["points"], 637u);
  EXPECT_GT(json["bytes"].get<std::uint64_t>(), 0u);
  ASSERT_EQ(json["scans"].size(), 1u);
  EXPECT_EQ(json["scans"][0]["name"], "sample-0");
  EXPECT_EQ(json["scans"][0]["no_return"], 163u);
  EXPECT_EQ(json["scans"][0]["columns"], 40);
  ASSERT_EQ(json["layers"].size(), 1u);
  EXPECT_EQ(json["layers"][0]["name"], "points");
  EXPECT_EQ(json["layers"][0]["tiles"], 6);
}

TEST(Cli, VerifyPassesCleanArchiveAndNamesDamagedTile) {
  TempDir dir;
  WriteSampleArchive(dir.Sub("a"));
  const auto clean = Cli({"verify", dir.Sub("a")});
  EXPECT_EQ(clean.exit_code, 0) << clean.err;
  EXPECT_NE(clean.out.find("6 tiles"), std::string::npos) << clean.out;

  // Damage one stored tile in place through LMDB itself (the blob's last byte).
  {
    MDB_env* env = nullptr;
    ASSERT_EQ(mdb_env_create(&env), 0);
    mdb_env_set_maxdbs(env, 4);
    ASSERT_EQ(mdb_env_open(env, dir.Sub("a").c_str(), 0, 0644), 0);
    MDB_txn* txn = nullptr;
    MDB_dbi dbi;
    ASSERT_EQ(mdb_txn_begin(env, nullptr, 0, &txn), 0);
    ASSERT_EQ(mdb_dbi_open(txn, "tiles", 0, &dbi), 0);
    const auto key_bytes = EncodeTileKey({0, kPointsLayer, 1, 2});
    MDB_val key{key_bytes.size(), const_cast<std::uint8_t*>(key_bytes.data())}, value;
    ASSERT_EQ(mdb_get(txn, dbi, &key, &value), 0);
    std::vector<std::uint8_t> damaged(static_cast<std::uint8_t*>(value.mv_data),
                                      static_cast<std::uint8_t*>(value.mv_data) + value.mv_size);
    damaged[damaged.size() / 2] ^= 0xff;
    MDB_val replacement{damaged.size(), damaged.data()};
    ASSERT_EQ(mdb_put(txn, dbi, &key, &replacement, 0), 0);
    ASSERT_EQ(mdb_txn_commit(txn), 0);
    mdb_env_close(env);
  }
  const auto bad = Cli({"verify", dir.Sub("a")});
  EXPECT_EQ(bad.exit_code, 3);
  EXPECT_NE(bad.err.find("scan 0 layer 'points' tile (1, 2)"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace asbuilt
