// `asbuilt register --site --cluster local:N` as a user runs it (issue 24): the site's pairwise
// registrations spread over MPI workers, the pose graph solved once by rank 0 — the report and
// the poses written are the single process's, bit for bit.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "storage/archive_meta.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::TempDir;

// The JSON without what a run's timing sets (keys ending in "seconds").
nlohmann::json Untimed(nlohmann::json j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      const std::string& key = it.key();
      if (key.size() >= 7 && key.compare(key.size() - 7, 7, "seconds") == 0)
        it = j.erase(it);
      else
        *it++ = Untimed(*it);
    }
  } else if (j.is_array()) {
    for (auto& item : j)
      item = Untimed(item);
  }
  return j;
}

std::vector<std::array<double, 16>> Poses(const std::string& archive) {
  const auto store = OpenArchive(archive, {.read_only = true}).value();
  std::vector<std::array<double, 16>> poses;
  for (const ScanInfo& scan : ReadScans(*store).value())
    poses.push_back(scan.pose);
  return poses;
}

TEST(ClusterSite, ThreeWorkersRegisterTheSitesPairsAndRankZeroWritesTheOneProcessPoses) {
  TempDir dir;
  const std::string one = dir.Sub("one"), many = dir.Sub("many");
  ASSERT_EQ(Cli({"simulate", "--scene", "hall", "--stations", "3", "--grid", "360x180", "-o",
                 dir.Sub("h.ptx"), "-q"})
                .exit_code,
            0);
  ASSERT_EQ(Cli({"ingest", one, dir.Sub("h.ptx"), "-q"}).exit_code, 0);
  ASSERT_EQ(Cli({"normals", one, "-q"}).exit_code, 0);
  std::filesystem::copy(one, many, std::filesystem::copy_options::recursive);
  const std::vector<std::string> site = {"--site", "--method",         "icp",    "--pairs",
                                         "all",    "--accept-flagged", "--json", "-q"};
  std::vector<std::string> args = {"register", one};
  args.insert(args.end(), site.begin(), site.end());
  const auto alone = Cli(args);
  ASSERT_EQ(alone.exit_code, 0) << alone.err;
  args[1] = many;
  args.insert(args.end(), {"--cluster", "local:3"});
  const auto spread = Cli(args);
  ASSERT_EQ(spread.exit_code, 0) << spread.err;
  const auto a = nlohmann::json::parse(alone.out, nullptr, false);
  const auto b = nlohmann::json::parse(spread.out, nullptr, false);
  ASSERT_TRUE(a.is_object()) << alone.out;
  ASSERT_TRUE(b.is_object()) << spread.out;
  EXPECT_EQ(a.at("pairs").size(), 3u);
  EXPECT_TRUE(a.at("written").get<bool>());
  EXPECT_EQ(Untimed(b), Untimed(a));
  EXPECT_EQ(Poses(many), Poses(one));
  // --cluster is the site's: a pair's registration stays one process's.
  const auto pair = Cli({"register", many, "--scan", "1", "--to", "0", "--cluster", "local:2"});
  EXPECT_EQ(pair.exit_code, 1);
  EXPECT_NE(pair.err.find("--cluster goes with --site"), std::string::npos) << pair.err;
}

}  // namespace
}  // namespace asbuilt
