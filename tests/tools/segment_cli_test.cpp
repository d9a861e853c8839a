// `asbuilt segment` as a user runs it on the damaged monument: the regions found from a
// threshold and their report (sides, K), the regions layer drawn by `image --kind regions`, the
// patches and region files `export-mesh --region` reads, the threshold method, and the errors of
// a seed on intact surface, a missing distance layer and a missing seed.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;

// The lowest façade and the terrace top above it (the ground's K is its distance to the
// monument: metres, and joined to the ramp).
const char* kFacade = "-15,-19.5,0.03,15,-12.5,2.5";

class SegmentCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto made = testing::SimulateScan(dir_, {.scene = "monument-damaged",
                                                   .grid = "360x180",
                                                   .simulate = {"--model-out", dir_.Sub("s.off")},
                                                   .visitors = {"mesh"}});
    ASSERT_EQ(made.exit_code, 0) << made.err;
  }
  testing::CommandResult Distance() {
    return Cli({"distance", dir_.Sub("a"), "--scan", "0", "--model", dir_.Sub("s.off"), "--quiet"});
  }
  testing::TempDir dir_;
};

TEST_F(SegmentCli, FindsTheThreeDamagesWritesTheLayerAndPatches) {
  ASSERT_EQ(Distance().exit_code, 0);
  const auto run = Cli({"segment", dir_.Sub("a"), "--scan", "0", "--threshold", "0.0055", "--band",
                        "0.01", "--bbox", kFacade, "--regions-out", dir_.Sub("r"), "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto report = nlohmann::json::parse(run.out);
  ASSERT_EQ(report["regions"].size(), 3u) << run.out;
  int removed = 0, added = 0;
  for (const auto& r : report["regions"]) {
    const bool is_added = r["side"] == "added";
    (is_added ? added : removed) += 1;
    EXPECT_EQ(is_added, r["mean_k"].get<double>() > 0);
    EXPECT_TRUE(r["converged"].get<bool>());
    EXPECT_GT(r["area_m2"].get<double>(), 0.5);
    const std::string base = dir_.Sub("r/region-" + std::to_string(r["id"].get<int>()));
    EXPECT_TRUE(std::filesystem::exists(base + ".off"));
    const auto mesh = Cli({"export-mesh", dir_.Sub("a"), "--scan", "0", "--region",
                           base + "-scan-0.asbreg", "-o", dir_.Sub("p.off")});
    EXPECT_EQ(mesh.exit_code, 0) << mesh.err;
  }
  EXPECT_EQ(removed, 2);  // breach, cavity
  EXPECT_EQ(added, 1);    // ramp
  const auto image =
      Cli({"image", dir_.Sub("a"), "--scan", "0", "--kind", "regions", "-o", dir_.Sub("r.png")});
  EXPECT_EQ(image.exit_code, 0) << image.err;
  EXPECT_TRUE(std::filesystem::exists(dir_.Sub("r.png")));
  // The baseline over the same sector finds the same three.
  const auto baseline = Cli({"segment", dir_.Sub("a"), "--scan", "0", "--method", "threshold",
                             "--band", "0.01", "--bbox", kFacade, "--json"});
  ASSERT_EQ(baseline.exit_code, 0) << baseline.err;
  EXPECT_EQ(nlohmann::json::parse(baseline.out)["regions"].size(), 3u);
}

TEST_F(SegmentCli, BadSeedsAndMissingLayersAreClearErrors) {
  const auto no_distance =
      Cli({"segment", dir_.Sub("a"), "--scan", "0", "--threshold", "0.01", "--bbox", kFacade});
  EXPECT_EQ(no_distance.exit_code, 2);
  EXPECT_NE(no_distance.err.find("asbuilt distance"), std::string::npos) << no_distance.err;
  ASSERT_EQ(Distance().exit_code, 0);
  const auto no_seed = Cli({"segment", dir_.Sub("a"), "--scan", "0", "--bbox", kFacade});
  EXPECT_EQ(no_seed.exit_code, 1) << no_seed.err;
  EXPECT_NE(no_seed.err.find("give a seed"), std::string::npos) << no_seed.err;
  // The façade at (1.5, −15, 1.0), between the cavity and the breach (the station stands at
  // (0, −22.5, 1.6); 1° × 0.83° cells): K ≈ 0, nothing to segment.
  const auto flat = Cli({"segment", dir_.Sub("a"), "--scan", "0", "--seed-pixel", "78,113",
                         "--band", "0.01", "--bbox", kFacade});
  EXPECT_EQ(flat.exit_code, 2) << flat.err;
  EXPECT_NE(flat.err.find("K ≈ 0"), std::string::npos) << flat.err;
  const auto sky = Cli({"segment", dir_.Sub("a"), "--scan", "0", "--seed-pixel", "1,1"});
  EXPECT_EQ(sky.exit_code, 2) << sky.err;
  EXPECT_NE(sky.err.find("no mesh vertex"), std::string::npos) << sky.err;
  const auto empty_box = Cli({"segment", dir_.Sub("a"), "--scan", "0", "--threshold", "0.01",
                              "--bbox", "100,100,100,101,101,101"});
  EXPECT_EQ(empty_box.exit_code, 1) << empty_box.err;
  EXPECT_NE(empty_box.err.find("holds no mesh triangle"), std::string::npos) << empty_box.err;
}

}  // namespace
}  // namespace asbuilt
