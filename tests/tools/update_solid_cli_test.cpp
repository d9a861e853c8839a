// `asbuilt update-solid` as a user runs it on the damaged monument: the whole update in one
// command (distance, regions, closing, Boolean), its report against the simulator's damage, H a
// valid solid, the layered model, and the refusal of a sector that does not overlap the model.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_output.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;

const char* kFacade = "-15,-19.5,0.03,15,-12.5,2.5";

class UpdateSolidCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto made = testing::SimulateScan(
        dir_, {.scene = "monument-damaged",
               .grid = "720x360",
               .simulate = {"--model-out", dir_.Sub("s.off"), "--layers-out", dir_.Sub("layers")},
               .visitors = {"mesh"}});
    ASSERT_EQ(made.exit_code, 0) << made.err;
  }
  std::vector<std::string> Args(const std::string& model, const std::string& output) {
    return {"update-solid",          dir_.Sub("a"), "--model", model,   "--scan", "0",
            "--threshold",           "0.0055",      "--band",  "0.01",  "--bbox", kFacade,
            "--skip-failed-regions", "-o",          output,    "--json"};
  }
  testing::TempDir dir_;
};

TEST_F(UpdateSolidCli, UpdatesTheMonumentByItsDamageAndReportsEachRegion) {
  const auto run = Cli(Args(dir_.Sub("s.off"), dir_.Sub("h.off")));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto report = nlohmann::json::parse(run.out);
  ASSERT_EQ(report["regions"].size(), 3u) << run.out;
  // Every stage ran and was timed.
  EXPECT_GE(report["stages"].size(), 6u);
  // H is a valid solid (check-solid exits 0) and lost what the removed regions took.
  EXPECT_EQ(Cli({"check-solid", dir_.Sub("h.off")}).exit_code, 0);
  EXPECT_NEAR(report["volume_before"].get<double>(), 3888, 1e-6);
  std::ifstream in(dir_.Sub("t.json"));
  const auto truth = nlohmann::json::parse(in);
  // Each region applied changed the volume of the true damage of its side nearest to it; one
  // that could not be closed says why (the breach: its border runs over two faces).
  std::size_t applied = 0;
  for (const auto& r : report["regions"]) {
    if (r.contains("error")) {
      EXPECT_FALSE(r["error"].get<std::string>().empty());
      continue;
    }
    ++applied;
    const double changed = r["volume_changed_m3"].get<double>();
    double nearest = 1e9;
    for (const auto& d : truth["damage"])
      if (d["kind"] == r["side"] &&
          std::abs(d["volume_m3"].get<double>() - changed) < std::abs(nearest - changed))
        nearest = d["volume_m3"].get<double>();
    // One station at 720 × 360 sees each damage from afar: within 8 % here.
    EXPECT_NEAR(changed, nearest, 0.08 * nearest) << r.dump();
  }
  EXPECT_GE(applied, 2u) << run.out;
}

TEST_F(UpdateSolidCli, ALayeredModelGivesClosedLayersThatAddUpToH) {
  const auto whole = Cli(Args(dir_.Sub("s.off"), dir_.Sub("h.off")));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  auto args = Args(dir_.Sub("s.off"), dir_.Sub("hl.off"));
  args.push_back("--layers");
  args.push_back(dir_.Sub("layers"));
  const auto run = Cli(args);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto report = nlohmann::json::parse(run.out);
  ASSERT_EQ(report["layers"].size(), 3u) << run.out;
  double sum = 0;
  for (const auto& layer : report["layers"])
    sum += layer["volume_after"].get<double>();
  const double h = nlohmann::json::parse(whole.out)["volume_after"].get<double>();
  EXPECT_NEAR(sum, h, 1e-6 * h);
  for (const auto& file : report["files"])
    EXPECT_EQ(Cli({"check-solid", file.get<std::string>()}).exit_code, 0) << file;
}

TEST_F(UpdateSolidCli, ASectorThatDoesNotOverlapTheModelIsRefused) {
  SolidMesh model = ReadSolidMesh(dir_.Sub("s.off")).value();
  for (auto& v : model.mesh.vertices)
    v[0] += 500;
  ASSERT_TRUE(WriteSolidMesh(model.mesh, dir_.Sub("far.off"), "moved away").ok());
  const auto run = Cli(Args(dir_.Sub("far.off"), dir_.Sub("h.off")));
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("does not overlap"), std::string::npos) << run.err;
}

}  // namespace
}  // namespace asbuilt
