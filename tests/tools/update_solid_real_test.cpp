// `asbuilt update-solid` on real data: the Stanford bunny's first range scan (bun000.ply, in
// ../shared/data/real) against a box slab through it. Its curved real borders close in some
// regions and not others, and the Boolean meets near-degenerate contact: each region the update
// cannot take must be refused with its reason while the rest are applied and H stays valid.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "algorithms/update/mesh_output.hpp"
#include "tests/algorithms/update/analytic_meshes.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;

const std::string kBunny = std::string(ASBUILT_SHARED_DATA_DIR) + "/real/ply-range/bun000.ply";

class UpdateSolidBunny : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kBunny)) GTEST_SKIP() << kBunny << " is absent";
    ASSERT_EQ(Cli({"ingest", dir_.Sub("a"), kBunny, "--quiet"}).exit_code, 0);
    ASSERT_EQ(Cli({"mesh", dir_.Sub("a"), "--quiet"}).exit_code, 0);
  }
  // The update against a 0.2 × 0.06 × 0.2 m slab at heights y0..y0 + 0.06; its report.
  nlohmann::json Update(double y0, const std::string& bbox) {
    const TriangleMesh box = testing::BoxMesh({-0.1, y0, -0.1}, {0.1, y0 + 0.06, 0.1});
    EXPECT_TRUE(WriteSolidMesh(box, dir_.Sub("box.off"), "slab through the bunny").ok());
    std::vector<std::string> args = {"update-solid",
                                     dir_.Sub("a"),
                                     "--model",
                                     dir_.Sub("box.off"),
                                     "--scan",
                                     "0",
                                     "--threshold",
                                     "0.002",
                                     "--band",
                                     "0.004",
                                     "--skip-failed-regions",
                                     "-o",
                                     dir_.Sub("h.off"),
                                     "--json"};
    if (!bbox.empty()) args.insert(args.end(), {"--bbox", bbox});
    const auto run = Cli(args);
    EXPECT_EQ(run.exit_code, 0) << run.err;
    if (run.exit_code != 0) return {};
    return nlohmann::json::parse(run.out);
  }
  // H valid, at least one region applied, every other refused with its reason.
  void ExpectAppliedOrRefused(const nlohmann::json& report, std::size_t& refused_by_boolean) {
    EXPECT_EQ(Cli({"check-solid", dir_.Sub("h.off")}).exit_code, 0);
    std::size_t applied = 0;
    refused_by_boolean = 0;
    for (const auto& r : report["regions"]) {
      if (!r.contains("error")) {
        ++applied;
        continue;
      }
      EXPECT_FALSE(r["error"].get<std::string>().empty()) << r.dump();
      if (r["error"].get<std::string>().starts_with("boolean:")) ++refused_by_boolean;
    }
    EXPECT_GE(applied, 1u) << report.dump();
  }
  testing::TempDir dir_;
};

// The slab's top at y = 0.17 lies above the ears' base: a removed patch dips up to 14 mm inside
// the box and its border stays 2 mm short of the box's top, so the seed's plane cover (criterion
// 1) lay inside S too and G* was a closed void in it — S − G* had an inward-wound shell and the
// whole run failed ("inward orientation: 2 shells"). The cover is now kept on its side of S (the
// extruded cover takes such a border) and a G* wholly inside S is refused by the Boolean.
TEST_F(UpdateSolidBunny, ARemovedPatchWhoseBorderStaysInsideTheModelMakesNoVoidInH) {
  const nlohmann::json report = Update(0.11, "-0.09,0.14,-0.045,-0.055,0.18,0.01");
  ASSERT_FALSE(report.empty());
  std::size_t refused_by_boolean = 0;
  ExpectAppliedOrRefused(report, refused_by_boolean);
  for (const auto& r : report["regions"])
    if (r.contains("closed") && !r.contains("error")) {
      EXPECT_NE(r["closed"]["criterion"], 1) << r.dump();
    }
}

// The whole scan against the slab at y 0.05–0.11: the second region applied rounds H into gaps
// and self-intersections (near-degenerate contact with the first's cut); it is left out with that
// reason, the others applied, H valid (before: the run failed as a whole).
class SlowUpdateSolidBunny : public UpdateSolidBunny {};
TEST_F(SlowUpdateSolidBunny, ARegionTheBooleanFailsOnIsRefusedAndTheRunGoesOn) {
  const nlohmann::json report = Update(0.05, "");
  ASSERT_FALSE(report.empty());
  std::size_t refused_by_boolean = 0;
  ExpectAppliedOrRefused(report, refused_by_boolean);
  EXPECT_GE(refused_by_boolean, 1u) << report.dump();
}

}  // namespace
}  // namespace asbuilt
