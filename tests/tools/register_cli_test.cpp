// `asbuilt register` as a user runs it, on stations of the simulated hall: --dry-run writes
// nothing, and bad input (scans that do not overlap, wrong and malformed match files,
// conflicting modes) ends in a clear error or a flagged result that is not written.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

#include "storage/rigid_transform.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::CommandResult;
using testing::TempDir;

nlohmann::json Parse(const CommandResult& r) {
  return nlohmann::json::parse(r.out, nullptr, false);
}

std::uint64_t PoseVersionOf(const std::string& archive) {
  const CommandResult r = Cli({"pose", archive, "list", "--json"});
  return Parse(r).at("version").get<std::uint64_t>();
}

// A hall archive of `stations` stations with normals, made once per grid and copied per test.
std::string HallArchive(const TempDir& dir, int stations, const std::string& grid) {
  static std::map<std::string, std::unique_ptr<TempDir>> made;
  const std::string key = std::to_string(stations) + "@" + grid;
  auto& source = made[key];
  if (!source) {
    source = std::make_unique<TempDir>();
    const auto sim = Cli({"simulate", "--scene", "hall", "--stations", std::to_string(stations),
                          "--grid", grid, "-o", source->Sub("h.ptx"), "-q"});
    EXPECT_EQ(sim.exit_code, 0) << sim.err;
    EXPECT_EQ(Cli({"ingest", source->Sub("a"), source->Sub("h.ptx"), "-q"}).exit_code, 0);
    EXPECT_EQ(Cli({"normals", source->Sub("a"), "-q"}).exit_code, 0);
  }
  std::filesystem::copy(source->Sub("a"), dir.Sub("a"), std::filesystem::copy_options::recursive);
  return dir.Sub("a");
}

TEST(RegisterCli, DryRunPrintsThePoseAndWritesNothing) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  const CommandResult r = Cli({"register", a, "--scan", "2", "--to", "1", "--method", "icp",
                               "--dry-run", "--accept-flagged", "--json", "-q"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = Parse(r);
  EXPECT_FALSE(j.at("written").get<bool>());
  EXPECT_EQ(j.at("registration").at("method"), "icp");
  EXPECT_TRUE(j.at("pose").contains("quaternion"));
  EXPECT_GT(j.at("registration").at("iterations").get<int>(), 0);
  EXPECT_EQ(PoseVersionOf(a), 0u);
}

TEST(RegisterCli, AWrongMatchFileIsFlaggedAndAMalformedOneNamed) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  // Source line i matched to target line i + 1: no rigid motion fits them.
  nlohmann::json wrong = nlohmann::json::array();
  for (int i = 0; i < 8; ++i)
    wrong.push_back({{"source", i}, {"target", i + 1}});
  std::ofstream(dir.Sub("wrong.json")) << wrong.dump();
  CommandResult r = Cli({"register", a, "--scan", "1", "--to", "0", "--method", "lines",
                         "--matches", dir.Sub("wrong.json"), "--json", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("flagged"), std::string::npos) << r.err;
  const nlohmann::json j = Parse(r);
  EXPECT_FALSE(j.at("written").get<bool>());
  EXPECT_FALSE(j.at("flags").empty());
  EXPECT_EQ(PoseVersionOf(a), 0u);
  std::ofstream(dir.Sub("bad.json")) << "[{\"source\": 0, \"target\": 99999}]";
  r = Cli({"register", a, "--scan", "1", "--to", "0", "--matches", dir.Sub("bad.json")});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.json"), std::string::npos) << r.err;
  EXPECT_EQ(PoseVersionOf(a), 0u);
}

TEST(RegisterCli, ScansThatDoNotOverlapAreNotWritten) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  // A monument station in the hall's archive: nothing of one is in the other.
  ASSERT_EQ(
      Cli({"simulate", "--scene", "monument", "--grid", "720x360", "-o", dir.Sub("m.ptx"), "-q"})
          .exit_code,
      0);
  ASSERT_EQ(Cli({"ingest", a, dir.Sub("m.ptx"), "-q"}).exit_code, 0);
  ASSERT_EQ(Cli({"normals", a, "-q"}).exit_code, 0);
  const CommandResult r = Cli({"register", a, "--scan", "3", "--to", "0", "--json", "-q"});
  EXPECT_EQ(r.exit_code, 2) << r.err << r.out;
  EXPECT_EQ(PoseVersionOf(a), 0u);
  std::printf("monument to hall: %s\n", r.err.c_str());
}

TEST(RegisterCli, RefusesConflictingModes) {
  TempDir dir;
  const std::string a = HallArchive(dir, 3, "720x360");
  EXPECT_EQ(Cli({"register", a, "--scan", "1"}).exit_code, 1);
  EXPECT_EQ(Cli({"register", a, "--scan", "1", "--to", "0", "--site"}).exit_code, 1);
  EXPECT_EQ(Cli({"register", a, "--scan", "1", "--to", "0", "--method", "magic"}).exit_code, 1);
  EXPECT_EQ(Cli({"register", a, "--scan", "1", "--to", "9"}).exit_code, 2);
  EXPECT_EQ(Cli({"register", a, "--site", "--scans", "0"}).exit_code, 1);
}

}  // namespace
}  // namespace asbuilt
