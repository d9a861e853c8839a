// `asbuilt check-solid` and `asbuilt mesh-to-solid` as a user runs them: OFF files of a closed
// cube and of broken ones, the pathologies named on stdout/stderr, exit 2 when invalid, the STEP
// written and checked back.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::TempDir;

constexpr const char* kCubeVertices = "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n1 0 1\n0 1 1\n1 1 1\n";
constexpr const char* kCubeFaces =
    "3 0 2 1\n3 1 2 3\n3 4 5 6\n3 5 7 6\n3 0 1 4\n3 1 5 4\n"
    "3 2 6 3\n3 3 6 7\n3 0 4 2\n3 2 4 6\n3 1 3 5\n";  // the twelfth, 3 3 7 5, added by Cube()

std::string Cube(const TempDir& dir, const std::string& name, bool closed, bool extra_vertex) {
  const std::string path = dir.Sub(name);
  std::ofstream out(path);
  out << "OFF\n" << (extra_vertex ? 9 : 8) << " " << (closed ? 12 : 11) << " 0\n" << kCubeVertices;
  if (extra_vertex) out << "5 5 5\n";
  out << kCubeFaces << (closed ? "3 3 7 5\n" : "");
  return path;
}

TEST(SolidCli, ValidCubeChecksAndBecomesAStep) {
  TempDir dir;
  const std::string cube = Cube(dir, "cube.off", true, false);
  const auto checked = Cli({"check-solid", cube, "--json"});
  ASSERT_EQ(checked.exit_code, 0) << checked.err;
  const nlohmann::json report = nlohmann::json::parse(checked.out);
  EXPECT_TRUE(report["valid"].get<bool>());
  EXPECT_EQ(report["triangles"], 12);
  EXPECT_DOUBLE_EQ(report["signed_volume"].get<double>(), 1.0);
  EXPECT_EQ(report["pathologies"]["gaps"]["count"], 0);

  const std::string step = dir.Sub("cube.step");
  const auto made = Cli({"mesh-to-solid", cube, "-o", step, "--json"});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const nlohmann::json result = nlohmann::json::parse(made.out);
  EXPECT_NEAR(result["solid_volume"].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(result["solids"], 1);
  ASSERT_TRUE(std::filesystem::exists(step));
  // The STEP checked back through its tessellation.
  const auto back = Cli({"check-solid", step});
  EXPECT_EQ(back.exit_code, 0) << back.out << back.err;
  EXPECT_NE(back.out.find("valid: a closed"), std::string::npos) << back.out;
}

TEST(SolidCli, BrokenCubeNamesItsPathologiesAndIsRefused) {
  TempDir dir;
  const std::string broken = Cube(dir, "broken.off", false, true);
  const auto checked = Cli({"check-solid", broken});
  EXPECT_EQ(checked.exit_code, 2);
  EXPECT_NE(checked.out.find("gaps"), std::string::npos) << checked.out;
  EXPECT_NE(checked.err.find("gaps: 3 border edges in 1 loop"), std::string::npos) << checked.err;
  EXPECT_NE(checked.err.find("unreferenced vertices: 1 vertices"), std::string::npos)
      << checked.err;
  const auto json = Cli({"check-solid", broken, "--json"});
  EXPECT_EQ(json.exit_code, 2);
  const nlohmann::json report = nlohmann::json::parse(json.out);
  EXPECT_FALSE(report["valid"].get<bool>());
  EXPECT_EQ(report["pathologies"]["unreferenced_vertices"]["examples"][0]["vertices"][0], 8);
  EXPECT_EQ(report["failed"], (nlohmann::json{"unreferenced vertices", "gaps"}));

  const std::string step = dir.Sub("broken.step");
  const auto made = Cli({"mesh-to-solid", broken, "-o", step});
  EXPECT_EQ(made.exit_code, 2);
  EXPECT_NE(made.err.find("gaps: 3 border edges"), std::string::npos) << made.err;
  EXPECT_FALSE(std::filesystem::exists(step));
}

}  // namespace
}  // namespace asbuilt
