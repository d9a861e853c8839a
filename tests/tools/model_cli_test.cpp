// `asbuilt model` as a user runs it: add (flags and --json), list, show, move, rotate, copy,
// delete, undo, redo, history; a refused edit changes nothing; stale scan sources are reported.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "engine/run/archive_lock.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using nlohmann::json;
using testing::Cli;
using testing::TempDir;

class ModelCli : public ::testing::Test {
 protected:
  void SetUp() override {
    auto store = OpenArchive(archive, {.create = true, .initial_map_bytes = 1u << 20});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    WriteBatch batch;
    ScanInfo scan;  // scan 0, for sources
    scan.columns = scan.rows = scan.tile_size = 64;
    PutScan(batch, scan);
    ASSERT_TRUE((*store)->Apply(batch).ok());
  }
  testing::CommandResult Model(std::vector<std::string> args) {
    args.insert(args.begin(), {"model", archive});
    return Cli(args);
  }
  json ModelJson(std::vector<std::string> args) {
    args.push_back("--json");
    const auto r = Model(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? json::parse(r.out) : json();
  }
  TempDir dir;
  std::string archive = dir.Sub("a");
};

TEST_F(ModelCli, AddsFromFlagsAndJsonAndListsAndShows) {
  const json pipe = ModelJson({"add", "pipe", "--start", "0,0,1", "--end", "4,0,1", "--diameter",
                               "0.219075", "--name", "line 1", "--designation", "NPS 8"});
  EXPECT_EQ(pipe["version"]["version"], 1);
  EXPECT_EQ(pipe["version"]["description"], "add pipe 1");
  EXPECT_EQ(pipe["features"][0]["end"], json::array({4.0, 0.0, 1.0}));
  EXPECT_EQ(pipe["features"][0]["standard"]["size"], "NPS 8");
  const auto ball = Model({"add", "ball", "--centre", "1,2,3", "--radius", "0.5"});
  ASSERT_EQ(ball.exit_code, 0) << ball.err;
  EXPECT_EQ(ball.out, "version 2: add ball 2 (1 added, 0 replaced, 0 removed)\n");
  ASSERT_EQ(Model({"add", "box", "--centre", "0,0,0", "--size", "1,2,3"}).exit_code, 0);

  // Any type from a file: an elbow and a cap connected to each other by the ids they give.
  std::ofstream(dir.Sub("parts.json")) << R"([
    {"id": 10, "type": "elbow", "centre": [4, 0.3, 1], "normal": [0, 0, 1], "start_dir": [0, -1, 0],
     "bend_radius": 0.3, "angle_deg": 90, "outer_diameter": 0.219, "sources": [{"scan_id": 0}],
     "connections": [{"port": 1, "other": 11, "other_port": 0}]},
    {"id": 11, "type": "cap", "base": [4.3, 0.3, 1], "direction": [0, 1, 0],
     "outer_diameter": 0.219, "height": 0.06,
     "connections": [{"port": 0, "other": 10, "other_port": 1}]}
  ])";
  const auto parts = Model({"add", "--json", dir.Sub("parts.json")});
  ASSERT_EQ(parts.exit_code, 0) << parts.err;
  EXPECT_EQ(json::parse(parts.out)["version"]["added"], json::array({10, 11}));
  // From standard input, an id of 0 takes the next free one.
  const auto piped = testing::RunCommand({ASBUILT_CLI, "model", archive, "add", "--json", "-"},
                                         R"({"type": "ball", "centre": [0, 0, 5], "radius": 0.2})");
  ASSERT_EQ(piped.exit_code, 0) << piped.err;
  EXPECT_EQ(json::parse(piped.out)["features"][0]["id"], 12);

  const auto list = Model({"list"});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("model version 5: 6 features"), std::string::npos) << list.out;
  EXPECT_NE(list.out.find("line 1"), std::string::npos);
  const json model = ModelJson({"list"});
  EXPECT_EQ(model["frame"], "world");
  EXPECT_EQ(model["features"].size(), 6u);
  EXPECT_EQ(ModelJson({"list", "--version", "2"})["features"].size(), 2u);
  const auto show = Model({"show", "10"});
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_DOUBLE_EQ(json::parse(show.out)["angle_deg"].get<double>(), 90);
  EXPECT_EQ(Model({"show", "99"}).exit_code, 2);
}

// A steel member by hand: along its centre line (`add steel`), or on the plane of a face fitted
// with its two ends (`from-fit --as steel`); a size the standard lacks names the nearest, and a
// refused member leaves the model as it was.
TEST_F(ModelCli, AddsASteelMemberOfACatalogueSectionAlongItsLineOrOnAFittedFace) {
  const json beam = ModelJson({"add", "steel", "--section", "H 300x300x10x15", "--start", "0,0,3",
                               "--end", "6,0,3", "--name", "beam A"});
  ASSERT_EQ(beam["features"].size(), 1u);
  const json& b = beam["features"][0];
  EXPECT_EQ(b["type"], "steel");
  EXPECT_EQ(b["name"], "beam A");
  EXPECT_EQ(b["standard"]["standard"], "JIS G 3192");
  EXPECT_EQ(b["standard"]["size"], "H 300x300x10x15");
  EXPECT_EQ(b["up"], json::array({0.0, 0.0, 1.0}));
  const auto unknown =
      Model({"add", "steel", "--section", "H 300x300x12x15", "--start", "0,0,0", "--end", "1,0,0"});
  EXPECT_EQ(unknown.exit_code, 1);
  EXPECT_NE(unknown.err.find("nearest: 'H 300x300x10x15'"), std::string::npos) << unknown.err;
  const auto column =
      Model({"add", "steel", "--section", "W12x65", "--start", "0,0,0", "--end", "0,0,4"});
  EXPECT_EQ(column.exit_code, 1);
  EXPECT_NE(column.err.find("direction of its web"), std::string::npos) << column.err;
  EXPECT_EQ(Model({"add", "steel", "--start", "0,0,0", "--end", "1,0,0"}).exit_code, 1);
  // On a fitted plane: the column's web face x = 2 seen from +x, its foot and top clicked.
  std::ofstream(dir.Sub("web.json"))
      << R"({"type": "plane", "normal": [1, 0, 0], "offset": -2, "scan": 0, "frame": "scanner",
             "rms": 0.001, "inliers": 5000})";
  const json web =
      ModelJson({"from-fit", "--surface", dir.Sub("web.json"), "--as", "steel", "--section",
                 "W12x65", "--face", "web", "--trace", "2,1,0", "--trace", "2,1,4"});
  ASSERT_EQ(web["features"].size(), 1u);
  const json& w = web["features"][0];
  EXPECT_EQ(w["standard"]["standard"], "ASTM A6");
  EXPECT_NEAR(w["start"][0].get<double>(), 2 - w["web_thickness"].get<double>() / 2, 1e-9);
  EXPECT_EQ(w["end"][2], 4.0);
  const auto off = Model({"from-fit", "--surface", dir.Sub("web.json"), "--as", "steel",
                          "--section", "W12x65", "--trace", "2,1,0", "--trace", "3,1,4"});
  EXPECT_EQ(off.exit_code, 1);
  EXPECT_NE(off.err.find("point 2 lies 1.000 m off the plane"), std::string::npos) << off.err;
  EXPECT_EQ(ModelJson({"list"})["features"].size(), 2u);  // the refused ones made nothing
  // Both are solids the STEP export takes.
  const auto step = Cli({"export-model", archive, "-o", dir.Sub("steel.step"), "-q"});
  EXPECT_EQ(step.exit_code, 0) << step.err;
}

TEST_F(ModelCli, MovesRotatesCopiesDeletesUndoesAndRedoes) {
  ASSERT_EQ(
      Model({"add", "pipe", "--start", "0,0,0", "--end", "1,0,0", "--diameter", "0.1"}).exit_code,
      0);
  const json moved = ModelJson({"move", "1", "--by", "0,0,2"});
  EXPECT_EQ(moved["features"][0]["start"], json::array({0.0, 0.0, 2.0}));
  const json turned =
      ModelJson({"rotate", "1", "--axis", "0,0,1", "--about", "0,0,0", "--deg", "90"});
  const json end = turned["features"][0]["end"];
  EXPECT_NEAR(end[0].get<double>(), 0, 1e-12);
  EXPECT_NEAR(end[1].get<double>(), 1, 1e-12);
  EXPECT_EQ(end[2], 2.0);
  const json copies = ModelJson({"copy", "1", "--count", "3", "--step", "0,5,0"});
  ASSERT_EQ(copies["features"].size(), 3u);
  EXPECT_EQ(copies["features"][2]["id"], 4);
  EXPECT_NEAR(copies["features"][2]["start"][1].get<double>(), 15, 1e-12);
  EXPECT_EQ(ModelJson({"delete", "2", "3"})["version"]["removed"], json::array({2, 3}));
  EXPECT_EQ(ModelJson({"list"})["features"].size(), 2u);

  const json undone = ModelJson({"undo"});
  EXPECT_EQ(undone["undone"]["description"], "delete 2 features");
  EXPECT_EQ(undone["head"], 4);
  EXPECT_EQ(ModelJson({"list"})["features"].size(), 4u);
  EXPECT_EQ(ModelJson({"redo"})["head"], 5);
  ASSERT_EQ(Model({"undo"}).exit_code, 0);
  ASSERT_EQ(Model({"undo"}).exit_code, 0);
  // A new edit at version 3 ends redo; the ids the undone copies had are not given again.
  const json added = ModelJson({"add", "ball", "--centre", "0,0,0", "--radius", "1"});
  EXPECT_EQ(added["features"][0]["id"], 5);
  const json history = ModelJson({"history"});
  EXPECT_EQ(history["head"], 6);
  ASSERT_EQ(history["versions"].size(), 4u);
  EXPECT_EQ(history["versions"][3]["parent"], 3);
  const auto text = Model({"history"});
  EXPECT_NE(text.out.find("*    6"), std::string::npos) << text.out;
  EXPECT_EQ(Model({"redo"}).exit_code, 1);
}

TEST_F(ModelCli, ARefusedEditChangesNothing) {
  ASSERT_EQ(Model({"add", "ball", "--centre", "0,0,0", "--radius", "1"}).exit_code, 0);
  const auto before = testing::DumpDatabase(archive, Db::kMeta);
  std::ofstream(dir.Sub("boolean.json"))
      << R"({"type": "boolean", "op": "union", "operands": [1, 7]})";
  const auto boolean = Model({"add", "--json", dir.Sub("boolean.json")});
  EXPECT_EQ(boolean.exit_code, 1);
  EXPECT_NE(boolean.err.find("operand feature 1 (ball) is not marked consumed"), std::string::npos)
      << boolean.err;
  std::ofstream(dir.Sub("typo.json")) << R"({"type": "ball", "centre": [0, 0, 0], "raduis": 1})";
  const auto typo = Model({"add", "--json", dir.Sub("typo.json")});
  EXPECT_EQ(typo.exit_code, 2);
  EXPECT_NE(typo.err.find("typo.json: ball: field 'radius' is missing"), std::string::npos)
      << typo.err;
  const auto zero = Model({"add", "ball", "--centre", "0,0,0", "--radius", "0"});
  EXPECT_EQ(zero.exit_code, 1);
  EXPECT_NE(zero.err.find("radius must be > 0"), std::string::npos) << zero.err;
  EXPECT_EQ(Model({"move", "9", "--by", "1,0,0"}).exit_code, 2);
  EXPECT_EQ(Model({"move", "1", "--by", "1,0"}).exit_code, 1);
  EXPECT_EQ(Model({"add", "pipe", "--json", dir.Sub("typo.json")}).exit_code, 1);
  EXPECT_EQ(testing::FirstDifference(testing::DumpDatabase(archive, Db::kMeta), before), "");
  {
    auto lock = ArchiveLock::Acquire(archive, "ingest");
    ASSERT_TRUE(lock.ok());
    const auto locked = Model({"add", "ball", "--centre", "0,0,0", "--radius", "1"});
    EXPECT_EQ(locked.exit_code, 1);
    EXPECT_NE(locked.err.find("ingest"), std::string::npos) << locked.err;
  }
  EXPECT_EQ(testing::FirstDifference(testing::DumpDatabase(archive, Db::kMeta), before), "");
  EXPECT_EQ(Cli({"model", dir.Sub("none"), "list"}).exit_code, 2);
}

TEST_F(ModelCli, ListReportsSourcesNamingMissingScans) {
  std::ofstream(dir.Sub("ball.json"))
      << R"({"type": "ball", "centre": [0, 0, 0], "radius": 1, "sources": [{"scan_id": 0}]})";
  ASSERT_EQ(Model({"add", "--json", dir.Sub("ball.json")}).exit_code, 0);
  {
    auto store = OpenArchive(archive, {});
    ASSERT_TRUE(store.ok());
    WriteBatch batch;
    DeleteScanRecord(batch, 0);
    ASSERT_TRUE((*store)->Apply(batch).ok());
  }
  const auto list = Model({"list"});
  ASSERT_EQ(list.exit_code, 0) << list.err;
  EXPECT_NE(list.out.find("(source scan 0 missing)"), std::string::npos) << list.out;
  EXPECT_NE(list.err.find("1 feature source(s) name scans the archive no longer has"),
            std::string::npos)
      << list.err;
  EXPECT_EQ(ModelJson({"list"})["missing_scans"], json::parse(R"([{"feature": 1, "scan": 0}])"));
}

TEST_F(ModelCli, VerifyAndListNameACorruptRecord) {
  ASSERT_EQ(Model({"add", "ball", "--centre", "0,0,0", "--radius", "1"}).exit_code, 0);
  const auto clean = Cli({"verify", archive});
  EXPECT_EQ(clean.exit_code, 0) << clean.err;
  {
    auto store = OpenArchive(archive, {});
    ASSERT_TRUE(store.ok());
    std::string key = "model/feature/";
    key += std::string("\0\0\0\0\0\0\0\x01\0\0\0\0\0\0\0\x01", 16);
    WriteBatch batch;
    batch.Put(Db::kMeta, std::string_view(key), std::vector<std::uint8_t>(40, 0x5a));
    ASSERT_TRUE((*store)->Apply(batch).ok());
  }
  const auto verify = Cli({"verify", archive});
  EXPECT_EQ(verify.exit_code, 3);
  EXPECT_NE(verify.err.find("meta: model feature 1 version 1"), std::string::npos) << verify.err;
  const auto list = Model({"list"});
  EXPECT_EQ(list.exit_code, 3);
  EXPECT_NE(list.err.find("corruption: model feature 1 version 1"), std::string::npos) << list.err;
}

}  // namespace
}  // namespace asbuilt
