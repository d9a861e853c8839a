// Commands on an unmerged archive (the shards of an `ingest --cluster` job before `merge`), as a
// user runs them: the reading ones find a scan in its shard and answer as on the single-process
// archive (`pose history` reads the base's history); the ones that work on the base store alone
// (poses, registration, layers of the update pipeline) refuse, naming `asbuilt merge` — before,
// they answered "no scan '1' in the archive (scans: none)" for scans that are there.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"
#include "tests/tools/cluster/cluster_fixture.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::TempDir;

// The planes document without its timing.
nlohmann::json Planes(const std::string& archive, const std::string& scan, const TempDir& dir) {
  const std::string out = dir.Sub("planes-" + std::to_string(std::hash<std::string>{}(archive)));
  const auto run = Cli({"planes", archive, "--scan", scan, "-o", out, "-q"});
  EXPECT_EQ(run.exit_code, 0) << run.err;
  std::ifstream in(out);
  nlohmann::json document = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
  document.erase("seconds");
  document["stats"].erase("seconds");
  document["source"].erase("archive");
  return document;
}

TEST(ClusterUnmerged, ReadingCommandsFindAShardsScanAndBaseStoreCommandsNameMerge) {
  TempDir dir;
  const auto files = testing::SimulatedScans(dir, 2, "180x90");
  const std::string single = testing::SingleProcess(dir, files, {"normals", "mesh"});
  const std::string archive = testing::Distributed(dir, "cluster", files, {"normals", "mesh"}, 2);
  ASSERT_TRUE(std::filesystem::exists(archive + "/shards/1/data.mdb"));

  // Reading: the scan of shard 1 as the single-process archive has it.
  const nlohmann::json planes = Planes(archive, "1", dir);
  ASSERT_TRUE(planes.contains("planes")) << planes.dump();
  EXPECT_EQ(planes, Planes(single, "1", dir));
  const std::vector<std::string> fit = {"--scan", "1", "--seed-pixel", "90,45", "--json", "-q"};
  auto fit_args = [&](const std::string& a) {
    std::vector<std::string> args = {"fit", a};
    args.insert(args.end(), fit.begin(), fit.end());
    return args;
  };
  const auto fitted = Cli(fit_args(archive));
  ASSERT_EQ(fitted.exit_code, 0) << fitted.err;
  EXPECT_EQ(fitted.out, Cli(fit_args(single)).out);

  // The poses' history is the base's, and names a shard's scan (none moved yet).
  const auto history = Cli({"pose", archive, "history", "--scan", "1", "--json"});
  EXPECT_EQ(history.exit_code, 0) << history.err;
  // The base store alone: refused by name, nothing written.
  for (const std::vector<std::string>& args :
       std::vector<std::vector<std::string>>{{"register", archive, "--site"},
                                             {"register", archive, "--scan", "1", "--to", "0"},
                                             {"pose", archive, "list"},
                                             {"segment", archive, "--scan", "1"}}) {
    const auto refused = Cli(args);
    EXPECT_NE(refused.exit_code, 0) << args[0] << " " << args[2];
    EXPECT_NE(refused.err.find("2 unmerged shard(s)"), std::string::npos) << refused.err;
    EXPECT_NE(refused.err.find("`asbuilt merge " + archive + "`"), std::string::npos)
        << refused.err;
  }
  // After the merge the same commands run.
  ASSERT_EQ(Cli({"merge", archive, "-q"}).exit_code, 0);
  const auto poses = Cli({"pose", archive, "list", "--json"});
  ASSERT_EQ(poses.exit_code, 0) << poses.err;
  EXPECT_EQ(nlohmann::json::parse(poses.out)["scans"].size(), 2u);
}

}  // namespace
}  // namespace asbuilt
