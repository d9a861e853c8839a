// `asbuilt update-solid` as a user runs it on the damaged monument: the whole update in one
// command (distance, regions, closing, Boolean), its report against the simulator's damage, H a
// valid solid, the layered model, and the refusal of a sector that does not overlap the model.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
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
  // Each region applied changed the volume of the true damage it lies in (by the truth's boxes).
  // The cavity and the ramp within 8 %; the breach, whose border runs over the façade and the
  // terrace's top, is closed by the extruded cover (criterion 3) and removes only what one
  // station sees of it: its left wall faces away from the scanner, so the cover, pushed towards
  // the station, stops at the shadow line the V's right edge casts — never more than the truth,
  // about 60 % of it here (a third along the model normal, before).
  std::size_t applied = 0;
  bool breach = false;
  for (const auto& r : report["regions"]) {
    ASSERT_FALSE(r.contains("error")) << r.dump();
    ++applied;
    const double changed = r["volume_changed_m3"].get<double>();
    const auto& c = r["closed"]["border_centroid"];
    const nlohmann::json* damage = nullptr;
    for (const auto& d : truth["damage"]) {
      const auto& lo = d["bbox"]["min"];
      const auto& hi = d["bbox"]["max"];
      bool inside = d["kind"] == r["side"];
      for (int k = 0; k < 3; ++k)
        inside = inside && c[k].get<double>() > lo[k].get<double>() - 0.5 &&
                 c[k].get<double>() < hi[k].get<double>() + 0.5;
      if (inside) damage = &d;
    }
    ASSERT_NE(damage, nullptr) << r.dump();
    const double truth_volume = (*damage)["volume_m3"].get<double>();
    if ((*damage)["name"] == "breach") {
      breach = true;
      EXPECT_EQ(r["closed"]["criterion"], 3) << r.dump();
      EXPECT_LT(changed, 1.02 * truth_volume) << r.dump();
      EXPECT_GT(changed, 0.25 * truth_volume) << r.dump();
      continue;
    }
    // One station at 720 × 360 sees each damage from afar: within 8 % here.
    EXPECT_NEAR(changed, truth_volume, 0.08 * truth_volume) << r.dump();
  }
  EXPECT_EQ(applied, 3u) << run.out;
  EXPECT_TRUE(breach) << run.out;
}

TEST_F(UpdateSolidCli, AnUpdateThatAppliesNoRegionIsAnErrorUnlessAllowed) {
  // A threshold no |K| reaches: nothing is segmented, H would be S.
  auto args = Args(dir_.Sub("s.off"), dir_.Sub("h.off"));
  for (std::size_t i = 0; i + 1 < args.size(); ++i)
    if (args[i] == "--threshold") args[i + 1] = "50";
  const auto refused = Cli(args);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("threshold"), std::string::npos) << refused.err;
  args.push_back("--allow-empty");
  const auto allowed = Cli(args);
  ASSERT_EQ(allowed.exit_code, 0) << allowed.err;
  const auto report = nlohmann::json::parse(allowed.out);
  EXPECT_EQ(report["regions"].size(), 0u);
  EXPECT_NEAR(report["volume_after"].get<double>(), 3888, 1e-6);
  EXPECT_EQ(Cli({"check-solid", dir_.Sub("h.off")}).exit_code, 0);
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

// Three stations (x = −8, 0, 8 at y = −22.5), each seeing part of the breach's V: the station at
// x = 0 misses its left wall, the one at x = 8 sees it. Each station's removed region is extruded
// towards its scanner (the air it saw inside S), and applied in turn they remove the union: the
// breach within 4 % of its truth (one station: a third of it; 720 × 360 measured −2.5 %), the
// cavity within 2 %, H valid.
TEST(SlowUpdateSolidStations, ThreeStationsRemoveTheBreachTheyEachSeePartOf) {
  testing::TempDir dir;
  const auto made =
      testing::SimulateScan(dir, {.scene = "monument-damaged",
                                  .grid = "720x360",
                                  .simulate = {"--stations", "3", "--model-out", dir.Sub("s.off")},
                                  .visitors = {"mesh"}});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const auto run = Cli({"update-solid",
                        dir.Sub("a"),
                        "--model",
                        dir.Sub("s.off"),
                        "--scan",
                        "0",
                        "--scan",
                        "1",
                        "--scan",
                        "2",
                        "--threshold",
                        "0.0055",
                        "--band",
                        "0.01",
                        "--bbox",
                        kFacade,
                        "--skip-failed-regions",
                        "-o",
                        dir.Sub("h.off"),
                        "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(Cli({"check-solid", dir.Sub("h.off")}).exit_code, 0);
  const auto report = nlohmann::json::parse(run.out);
  std::ifstream in(dir.Sub("t.json"));
  const auto truth = nlohmann::json::parse(in);
  std::map<std::string, double> removed;
  for (const auto& r : report["regions"]) {
    if (r.contains("error") || r["side"] != "removed") continue;
    const auto& c = r["closed"]["border_centroid"];
    for (const auto& d : truth["damage"]) {
      bool inside = d["kind"] == "removed";
      for (int k = 0; k < 3; ++k)
        inside = inside && c[k].get<double>() > d["bbox"]["min"][k].get<double>() - 0.5 &&
                 c[k].get<double>() < d["bbox"]["max"][k].get<double>() + 0.5;
      if (inside) removed[d["name"]] += r["volume_changed_m3"].get<double>();
    }
  }
  for (const auto& d : truth["damage"]) {
    if (d["kind"] != "removed") continue;
    const double t = d["volume_m3"].get<double>();
    EXPECT_NEAR(removed[d["name"]], t, (d["name"] == "breach" ? 0.04 : 0.02) * t) << d["name"];
  }
}

}  // namespace
}  // namespace asbuilt
