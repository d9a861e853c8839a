// `asbuilt boolean` as a user runs it on the simulator's monument-damaged model (--model-out) and
// layers (--layers-out): the breach's cutter subtracted (volume removed printed, H as OFF and STEP
// read back), a G* box through two layers cut layer by layer (one named STEP solid per layer,
// volumes adding up), and a region away from the model refused naming it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "algorithms/model/solids/model_export.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::TempDir;

// An axis-aligned box as OFF, wound outward.
std::string BoxFile(const TempDir& dir, const std::string& name, std::array<double, 3> lo,
                    std::array<double, 3> hi) {
  const std::string path = dir.Sub(name);
  std::ofstream out(path);
  out << "OFF\n8 12 0\n";
  for (int i = 0; i < 8; ++i)
    out << (i & 1 ? hi[0] : lo[0]) << " " << (i & 2 ? hi[1] : lo[1]) << " "
        << (i & 4 ? hi[2] : lo[2]) << "\n";
  out << "3 0 2 1\n3 1 2 3\n3 4 5 6\n3 5 7 6\n3 0 1 4\n3 1 5 4\n"
         "3 2 6 3\n3 3 6 7\n3 0 4 2\n3 2 4 6\n3 1 3 5\n3 3 7 5\n";
  return path;
}

struct Monument {
  std::string model, layers;
};

Monument Simulate(const TempDir& dir) {
  const auto simulated =
      Cli({"simulate", "--scene", "monument-damaged", "--stations", "1", "--grid", "36x18", "-o",
           dir.Sub("m.ptx"), "--model-out", dir.Sub("s.off"), "--layers-out", dir.Sub("layers")});
  EXPECT_EQ(simulated.exit_code, 0) << simulated.err;
  return {dir.Sub("s.off"), dir.Sub("layers")};
}

TEST(BooleanCli, BreachBoxRemovedFromTheMonumentAsOffAndStep) {
  TempDir dir;
  const Monument m = Simulate(dir);
  // The breach's bounding box, reaching 0.5 m out of the façade y = −15 and above the top z = 2:
  // removed 3 × 1.6 × 1.4 of terrace 1.
  const std::string g = BoxFile(dir, "g.off", {4.5, -15.5, 0.6}, {7.5, -13.4, 2.5});
  const std::string off = dir.Sub("h.off");
  auto run = Cli({"boolean", m.model, "--subtract", g, "-o", off, "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  nlohmann::json report = nlohmann::json::parse(run.out);
  EXPECT_NEAR(report["regions"][0]["volume"].get<double>(), 3 * 1.6 * 1.4, 1e-6);
  EXPECT_EQ(report["regions"][0]["side"], "removed");
  EXPECT_NEAR(report["volume_after"].get<double>(), 3888 - 6.72, 1e-6);
  const auto checked = Cli({"check-solid", off});
  EXPECT_EQ(checked.exit_code, 0) << checked.out << checked.err;
  // STEP: the B-rep built on H's mesh, read back through its tessellation.
  const std::string step = dir.Sub("h.step");
  run = Cli({"boolean", m.model, "--subtract", g, "-o", step});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.out.find("removed 6.72"), std::string::npos) << run.out;
  const auto back = Cli({"check-solid", step, "--json"});
  ASSERT_EQ(back.exit_code, 0) << back.out << back.err;
  EXPECT_NEAR(nlohmann::json::parse(back.out)["signed_volume"].get<double>(), 3888 - 6.72, 1e-6);
}

TEST(BooleanCli, LayersCutByABoxThroughTwoOfThemAddUp) {
  TempDir dir;
  const Monument m = Simulate(dir);
  const std::string g = BoxFile(dir, "g.off", {9, -13, 1}, {13, -9, 3});
  const std::string step = dir.Sub("h.step");
  const auto run =
      Cli({"boolean", m.model, "--subtract", g, "--layers", m.layers, "-o", step, "--json"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const nlohmann::json report = nlohmann::json::parse(run.out);
  ASSERT_EQ(report["layers"].size(), 3u);
  EXPECT_EQ(report["layers"][0]["name"], "layer-1");
  EXPECT_NEAR(report["layers"][0]["volume_after"].get<double>(), 1800 - 16, 1e-6);
  EXPECT_NEAR(report["layers"][1]["volume_after"].get<double>(), 1152 - 9, 1e-6);
  EXPECT_NEAR(report["layers"][2]["volume_after"].get<double>(), 936, 1e-6);
  EXPECT_NEAR(report["layers_volume_after"].get<double>(), report["volume_after"].get<double>(),
              1e-6 * 3863);
  // Three named solids in the STEP, each valid, of the layer's volume.
  Result<std::vector<StepSolid>> back = ReadStepSolids(step);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ASSERT_EQ(back.value().size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back.value()[k].name, "layer-" + std::to_string(k + 1));
    EXPECT_TRUE(back.value()[k].solid.Check().ok());
    EXPECT_NEAR(back.value()[k].solid.Volume(), report["layers"][k]["volume_after"].get<double>(),
                1e-6);
  }
  // As meshes: one file per layer, each a valid solid.
  const auto meshes =
      Cli({"boolean", m.model, "--subtract", g, "--layers", m.layers, "-o", dir.Sub("h.off")});
  ASSERT_EQ(meshes.exit_code, 0) << meshes.err;
  for (const char* layer : {"h-layer-1.off", "h-layer-2.off", "h-layer-3.off"}) {
    const auto checked = Cli({"check-solid", dir.Sub(layer)});
    EXPECT_EQ(checked.exit_code, 0) << layer << checked.out;
  }
}

TEST(BooleanCli, RegionAwayFromTheModelIsRefusedNamingIt) {
  TempDir dir;
  const Monument m = Simulate(dir);
  const std::string g = BoxFile(dir, "away.off", {40, 40, 0}, {41, 41, 1});
  const auto run = Cli({"boolean", m.model, "--subtract", g, "-o", dir.Sub("h.off")});
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("region 1 '" + g + "' does not touch the model"), std::string::npos)
      << run.err;
  EXPECT_FALSE(std::filesystem::exists(dir.Sub("h.off")));
}

}  // namespace
}  // namespace asbuilt
