// `asbuilt serve` and `asbuilt query` as a user runs them: what a query prints or writes is what
// the in-process command prints or writes, jobs run through a writable server, and the address
// rules hold.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/support/run_command.hpp"
#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::RunCommand;
using testing::ServerProcess;
using testing::TempDir;

using testing::Cli;

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class QueryCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    const auto simulated = Cli({"simulate", "--scene", "pipe-rack", "--stations", "2", "--grid",
                                "256x128", "--seed", "4", "-o", dir_->Sub("s.ptx"), "-q"});
    ASSERT_EQ(simulated.exit_code, 0) << simulated.err;
    const auto ingested = Cli({"ingest", dir_->Sub("a"), dir_->Sub("s.ptx"), "-q"});
    ASSERT_EQ(ingested.exit_code, 0) << ingested.err;
    const auto meshed = Cli({"mesh", dir_->Sub("a"), "-q"});
    ASSERT_EQ(meshed.exit_code, 0) << meshed.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  std::unique_ptr<ServerProcess> Serve(const std::string& archive,
                                       std::vector<std::string> extra = {}) {
    std::vector<std::string> argv{ASBUILT_CLI, "serve", archive, "--listen", "127.0.0.1:0"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return std::make_unique<ServerProcess>(argv, dir_->Sub("serve.err"));
  }
  static TempDir* dir_;
};

TempDir* QueryCli::dir_ = nullptr;

TEST_F(QueryCli, QueriesPrintAndWriteWhatTheInProcessCommandsDo) {
  auto server = Serve(dir_->Sub("a"));
  const std::string at = server->address();
  const auto info = Cli({"query", at, "info", "--json"});
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(info.out, Cli({"info", dir_->Sub("a"), "--json"}).out);
  const auto image = Cli({"query", at, "image", "--scan", "1", "--kind", "range", "--size",
                          "200x100", "-o", dir_->Sub("q.png")});
  ASSERT_EQ(image.exit_code, 0) << image.err;
  ASSERT_EQ(Cli({"image", dir_->Sub("a"), "--scan", "1", "--kind", "range", "--size", "200x100",
                 "-o", dir_->Sub("l.png"), "-q"})
                .exit_code,
            0);
  EXPECT_EQ(ReadFile(dir_->Sub("q.png")), ReadFile(dir_->Sub("l.png")));
  const std::vector<std::string> pick{"--scan", "0", "--azimuth", "20", "--zenith", "95", "--json"};
  std::vector<std::string> remote{"query", at, "pick"}, local{"pick", dir_->Sub("a")};
  remote.insert(remote.end(), pick.begin(), pick.end());
  local.insert(local.end(), pick.begin(), pick.end());
  const auto picked = Cli(remote);
  ASSERT_EQ(picked.exit_code, 0) << picked.err;
  EXPECT_EQ(picked.out, Cli(local).out);
  // Raw tiles land as the stored blobs; points as text lines.
  const auto tiles = Cli({"query", at, "tiles", "--scan", "0", "--raw", "-o", dir_->Sub("t")});
  ASSERT_EQ(tiles.exit_code, 0) << tiles.err;
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir_->Sub("t")), {}), 2 * 4);
  const auto points = Cli(
      {"query", at, "points", "--box", "-3,-3,-3,3,3,3", "--step", "2", "-o", dir_->Sub("p.xyz")});
  ASSERT_EQ(points.exit_code, 0) << points.err;
  EXPECT_NE(points.err.find("points from"), std::string::npos) << points.err;
  EXPECT_FALSE(ReadFile(dir_->Sub("p.xyz")).empty());
  // A stitched mesh: the PLY export-mesh writes (same layout, own comment line).
  const auto meshed = Cli({"query", at, "mesh", "--scan", "1", "--rect", "10,5,200,100", "--frame",
                           "world", "-o", dir_->Sub("q.ply")});
  ASSERT_EQ(meshed.exit_code, 0) << meshed.err;
  ASSERT_EQ(Cli({"export-mesh", dir_->Sub("a"), "--scan", "1", "--rect", "10,5,200,100", "--frame",
                 "world", "-o", dir_->Sub("l.ply"), "-q"})
                .exit_code,
            0);
  const auto without_comment = [](std::string ply) {
    const std::size_t comment = ply.find("comment ");
    return ply.erase(comment, ply.find('\n', comment) + 1 - comment);
  };
  const std::string served_mesh = ReadFile(dir_->Sub("q.ply"));
  EXPECT_GT(served_mesh.size(), 10000u);
  EXPECT_EQ(without_comment(served_mesh), without_comment(ReadFile(dir_->Sub("l.ply"))));
  // Errors keep their exit codes: a missing scan is bad input, a read-only server refuses jobs.
  EXPECT_EQ(Cli({"query", at, "image", "--scan", "9", "-o", dir_->Sub("x.png")}).exit_code, 2);
  const auto job = Cli({"query", at, "run", "smooth"});
  EXPECT_EQ(job.exit_code, 1);
  EXPECT_NE(job.err.find("read-only"), std::string::npos) << job.err;
  EXPECT_EQ(server->Stop(SIGINT), 0) << server->Stderr();
}

TEST_F(QueryCli, AJobThroughAWritableServerWritesWhatTheCommandWrites) {
  std::filesystem::copy(dir_->Sub("a"), dir_->Sub("served"),
                        std::filesystem::copy_options::recursive);
  std::filesystem::copy(dir_->Sub("a"), dir_->Sub("local"),
                        std::filesystem::copy_options::recursive);
  std::ofstream(dir_->Sub("token")) << "a-token-of-sixteen-bytes\n";
  auto server = Serve(dir_->Sub("served"), {"--writable", "--token-file", dir_->Sub("token")});
  const auto refused = Cli({"query", server->address(), "run", "normals", "--scan", "0"});
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.err.find("wrong token"), std::string::npos) << refused.err;
  const auto ran = Cli({"query", server->address(), "run", "normals", "--scan", "0", "--param",
                        "window=5", "--token-file", dir_->Sub("token")});
  ASSERT_EQ(ran.exit_code, 0) << ran.err;
  EXPECT_NE(ran.out.find("layer normals"), std::string::npos) << ran.out;
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
  ASSERT_EQ(Cli({"normals", dir_->Sub("local"), "--scan", "0", "--window", "5", "-q"}).exit_code,
            0);
  for (const char* archive : {"served", "local"})
    ASSERT_EQ(Cli({"export-points", dir_->Sub(archive), "--scan", "0", "--layer", "normals", "-o",
                   dir_->Sub(std::string(archive) + ".ply")})
                  .exit_code,
              0);
  EXPECT_EQ(ReadFile(dir_->Sub("served.ply")), ReadFile(dir_->Sub("local.ply")));
}

TEST_F(QueryCli, AddressRulesAndAnAbsentServerAreClearErrors) {
  const auto open = Cli({"serve", dir_->Sub("a"), "--listen", "0.0.0.0:0", "--writable"});
  EXPECT_EQ(open.exit_code, 1);
  EXPECT_NE(open.err.find("--token-file"), std::string::npos) << open.err;
  const auto bad = Cli({"serve", dir_->Sub("a"), "--listen", "nowhere"});
  EXPECT_EQ(bad.exit_code, 1);
  const auto missing = Cli({"serve", dir_->Sub("none"), "--listen", "127.0.0.1:0"});
  EXPECT_EQ(missing.exit_code, 2);
  // Port 1 on loopback: nobody listens.
  const auto absent = Cli({"query", "127.0.0.1:1", "info"});
  EXPECT_EQ(absent.exit_code, 3);
  EXPECT_NE(absent.err.find("127.0.0.1:1"), std::string::npos) << absent.err;
}

}  // namespace
}  // namespace asbuilt
