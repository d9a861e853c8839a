// The feature model through `asbuilt serve`, as the browser front end uses it: `query model` and
// `model-history` return what `asbuilt model A list|history --json` prints; edits, undo and redo
// go through a writer (a read-only server and a wrong token refuse; a refused edit returns the
// store's error and changes nothing); `model-mesh` returns each solid's closed mesh.
#include <gtest/gtest.h>

#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "storage/archive_meta.hpp"
#include "tests/support/archive_dump.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using nlohmann::json;
using testing::Cli;
using testing::ServerProcess;
using testing::TempDir;

constexpr const char* kToken = "a-token-of-sixteen-bytes";

class QueryModel : public ::testing::Test {
 protected:
  // An archive with scan 0 and three features: a pipe, a ball, a box (three versions).
  void SetUp() override {
    {
      auto store = OpenArchive(archive, {.create = true, .initial_map_bytes = 1u << 20});
      ASSERT_TRUE(store.ok()) << store.status().ToString();
      WriteBatch batch;
      ScanInfo scan;
      scan.columns = scan.rows = scan.tile_size = 64;
      PutScan(batch, scan);
      ASSERT_TRUE((*store)->Apply(batch).ok());
    }
    for (const std::vector<std::string>& add :
         {std::vector<std::string>{"pipe", "--start", "0,0,1", "--end", "4,0,1", "--diameter",
                                   "0.2", "--name", "line 1"},
          {"ball", "--centre", "1,2,3", "--radius", "0.5"},
          {"box", "--centre", "0,0,0", "--size", "1,2,3"}}) {
      std::vector<std::string> args{"model", archive, "add", "-q"};
      args.insert(args.end(), add.begin(), add.end());
      const auto r = Cli(args);
      ASSERT_EQ(r.exit_code, 0) << r.err;
    }
    std::ofstream(dir.Sub("token")) << kToken << "\n";
    std::ofstream(dir.Sub("wrong")) << "not-the-token-of-this-server\n";
  }
  std::unique_ptr<ServerProcess> Serve(bool writable) {
    std::vector<std::string> argv{ASBUILT_CLI, "serve", archive, "--listen", "127.0.0.1:0"};
    if (writable) argv.insert(argv.end(), {"--writable", "--token-file", dir.Sub("token")});
    return std::make_unique<ServerProcess>(argv, dir.Sub("serve.err"));
  }
  json Local(std::vector<std::string> args) {
    args.insert(args.begin(), {"model", archive});
    const auto r = Cli(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? json::parse(r.out) : json();
  }
  json Query(const ServerProcess& server, std::vector<std::string> args) {
    args.insert(args.begin(), {"query", server.address()});
    const auto r = Cli(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.exit_code == 0 ? json::parse(r.out) : json();
  }
  std::string Write(const std::string& name, const json& j) {
    std::ofstream(dir.Sub(name)) << j.dump();
    return dir.Sub(name);
  }
  TempDir dir;
  std::string archive = dir.Sub("a");
};

TEST_F(QueryModel, ServesTheModelAndItsHistoryAsTheCliPrintsThem) {
  auto server = Serve(false);
  const json head = Query(*server, {"model"});
  EXPECT_EQ(head.at("features").size(), 3u);
  EXPECT_EQ(head, Local({"list", "--json"}));
  EXPECT_EQ(Query(*server, {"model", "--version", "1"}),
            Local({"list", "--json", "--version", "1"}));
  EXPECT_EQ(Query(*server, {"model", "--version", "1"}).at("features").size(), 1u);
  EXPECT_EQ(Query(*server, {"model-history"}), Local({"history", "--json"}));
  const auto missing = Cli({"query", server->address(), "model", "--version", "9"});
  EXPECT_EQ(missing.exit_code, 2);  // not found
  EXPECT_NE(missing.err.find("9"), std::string::npos) << missing.err;
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

TEST_F(QueryModel, EditsUndoesAndRedoesThroughAWriterOnly) {
  const json before = Local({"list", "--json"});
  const json pipe = before.at("features").at(0);
  json moved = pipe;
  moved["start"] = json::array({0.0, 1.0, 1.0});
  moved["end"] = json::array({4.0, 1.0, 1.0});
  const std::string edit =
      Write("edit.json", {{"description", "move the pipe, drop the ball, add a ball"},
                          {"replaced", json::array({moved})},
                          {"removed", json::array({2})},
                          {"added", json::array({{{"type", "ball"},
                                                  {"centre", json::array({5.0, 5.0, 5.0})},
                                                  {"radius", 0.25}}})}});
  {
    auto read_only = Serve(false);
    const auto refused = Cli({"query", read_only->address(), "model-edit", "--json", edit});
    EXPECT_EQ(refused.exit_code, 1);
    EXPECT_NE(refused.err.find("read-only"), std::string::npos) << refused.err;
    EXPECT_EQ(read_only->Stop(SIGTERM), 0) << read_only->Stderr();
  }
  auto server = Serve(true);
  const auto wrong = Cli(
      {"query", server->address(), "model-edit", "--json", edit, "--token-file", dir.Sub("wrong")});
  EXPECT_EQ(wrong.exit_code, 1);
  EXPECT_NE(wrong.err.find("wrong token"), std::string::npos) << wrong.err;
  // An invalid edit (a ball of negative radius) is the store's error, and nothing changes.
  const std::string bad =
      Write("bad.json", {{"added", json::array({{{"type", "ball"},
                                                 {"centre", json::array({0.0, 0.0, 0.0})},
                                                 {"radius", -1.0}}})}});
  const auto refused = Cli(
      {"query", server->address(), "model-edit", "--json", bad, "--token-file", dir.Sub("token")});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("radius"), std::string::npos) << refused.err;
  EXPECT_EQ(Query(*server, {"model"}), before);
  // A malformed document names what is wrong.
  const auto unknown =
      Cli({"query", server->address(), "model-edit", "--json",
           Write("unknown.json", {{"add", json::array()}}), "--token-file", dir.Sub("token")});
  EXPECT_EQ(unknown.exit_code, 2);  // bad input
  EXPECT_NE(unknown.err.find("unknown field 'add'"), std::string::npos) << unknown.err;

  const json made =
      Query(*server, {"model-edit", "--json", edit, "--token-file", dir.Sub("token")});
  EXPECT_EQ(made.at("version").at("version"), 4);
  EXPECT_EQ(made.at("head"), 4);
  const json after = Query(*server, {"model"});
  EXPECT_EQ(after, Local({"list", "--json"}));
  ASSERT_EQ(after.at("features").size(), 3u);
  EXPECT_EQ(after["features"][0], moved);
  EXPECT_EQ(after["features"][1]["id"], 3);
  EXPECT_EQ(after["features"][2]["id"], 4);  // the next free id
  EXPECT_EQ(after["features"][2]["radius"], 0.25);

  const json undone = Query(*server, {"model-undo", "--token-file", dir.Sub("token")});
  EXPECT_EQ(undone.at("undone").at("version"), 4);
  EXPECT_EQ(undone.at("head"), 3);
  json at_three = Query(*server, {"model"});
  EXPECT_EQ(at_three.at("features"), before.at("features"));
  const json redone = Query(*server, {"model-redo", "--token-file", dir.Sub("token")});
  EXPECT_EQ(redone.at("head"), 4);
  EXPECT_EQ(Query(*server, {"model"}), after);
  const auto nothing =
      Cli({"query", server->address(), "model-redo", "--token-file", dir.Sub("token")});
  EXPECT_EQ(nothing.exit_code, 1) << nothing.out;
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
  EXPECT_EQ(Local({"history", "--json"}).at("head"), 4);
}

TEST_F(QueryModel, MeshesEachSolidClosedAndWithItsVolume) {
  auto server = Serve(false);
  const json meshes =
      Query(*server, {"model-mesh", "--chordal", "0.001", "-o", dir.Sub("m.ply"), "--json"});
  ASSERT_EQ(meshes.at("features").size(), 3u);
  EXPECT_EQ(meshes.at("version"), 3);
  const double pipe = std::numbers::pi * 0.1 * 0.1 * 4, ball = 4.0 / 3 * std::numbers::pi * 0.125;
  const double exact[] = {pipe, ball, 6.0};
  for (int i = 0; i < 3; ++i) {
    const json& f = meshes["features"][i];
    EXPECT_EQ(f.at("id"), i + 1);
    EXPECT_GT(f.at("triangles").get<int>(), 0);
    const double solid = f.at("solid_volume"), mesh = f.at("mesh_volume");
    EXPECT_NEAR(solid, exact[i], exact[i] * 1e-6) << f;
    EXPECT_NEAR(mesh, solid, solid * 0.01) << f;
  }
  std::ifstream ply(dir.Sub("m.ply"));
  std::string magic;
  ply >> magic;
  EXPECT_EQ(magic, "ply");
  const json one =
      Query(*server, {"model-mesh", "--feature", "2", "-o", dir.Sub("b.stl"), "--json"});
  ASSERT_EQ(one.at("features").size(), 1u);
  EXPECT_EQ(one["features"][0]["id"], 2);
  const auto unknown =
      Cli({"query", server->address(), "model-mesh", "--feature", "17", "-o", dir.Sub("x.ply")});
  EXPECT_EQ(unknown.exit_code, 2);  // not found
  EXPECT_NE(unknown.err.find("feature 17"), std::string::npos) << unknown.err;
  const auto coarse =
      Cli({"query", server->address(), "model-mesh", "--chordal", "0", "-o", dir.Sub("x.ply")});
  EXPECT_EQ(coarse.exit_code, 1);
  EXPECT_NE(coarse.err.find("chordal"), std::string::npos) << coarse.err;
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

}  // namespace
}  // namespace asbuilt
