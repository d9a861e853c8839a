// `asbuilt close` and `asbuilt remesh` as a user runs them: a dent patch closed into G* that
// check-solid accepts, with its report; a one-triangle patch refused; the simulator's undamaged
// monument (`simulate --model-out`) remeshed with its volume kept and checked valid.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "tests/algorithms/update/patch_meshes.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::TempDir;

std::string WriteOff(const TriangleMesh& mesh, const std::string& path) {
  std::ofstream out(path);
  out.precision(17);
  out << "OFF\n" << mesh.vertices.size() << " " << mesh.triangles.size() << " 0\n";
  for (const Vec3& v : mesh.vertices)
    out << v[0] << " " << v[1] << " " << v[2] << "\n";
  for (const auto& t : mesh.triangles)
    out << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  return path;
}

TEST(CloseCli, DentPatchBecomesAValidClosedMesh) {
  TempDir dir;
  const std::string patch = WriteOff(testing::CapPatch(1.0, 0.3, 32, 128), dir.Sub("dent.off"));
  const std::string g = dir.Sub("g.off");
  const auto closed = Cli({"close", patch, "--side", "removed", "-o", g, "--json"});
  ASSERT_EQ(closed.exit_code, 0) << closed.err;
  const nlohmann::json report = nlohmann::json::parse(closed.out);
  EXPECT_EQ(report["criterion"], 1);
  EXPECT_EQ(report["repaired"]["gaps_filled"], 0);
  const double d = report["offset"].get<double>();
  const double expected = testing::CapVolume(1.0, 0.3) + std::numbers::pi * d;
  EXPECT_NEAR(report["volume"].get<double>(), expected, 2e-3 * expected);
  const auto checked = Cli({"check-solid", g, "--json"});
  ASSERT_EQ(checked.exit_code, 0) << checked.out << checked.err;
  EXPECT_NEAR(nlohmann::json::parse(checked.out)["signed_volume"].get<double>(),
              report["volume"].get<double>(), 1e-6);
  const auto text = Cli({"close", patch, "--side", "removed", "-o", g, "--epsilon", "0.1"});
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("criterion 1"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("closed and valid"), std::string::npos) << text.out;
}

TEST(CloseCli, BadPatchesAndSidesAreRefused) {
  TempDir dir;
  TriangleMesh one;
  one.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  one.triangles = {{0, 1, 2}};
  const std::string patch = WriteOff(one, dir.Sub("one.off"));
  const auto refused = Cli({"close", patch, "--side", "removed", "-o", dir.Sub("g.off")});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("one.off: close: the patch is degenerate"), std::string::npos)
      << refused.err;
  EXPECT_FALSE(std::filesystem::exists(dir.Sub("g.off")));
  const auto side = Cli({"close", patch, "--side", "lost", "-o", dir.Sub("g.off")});
  EXPECT_EQ(side.exit_code, 1);
  EXPECT_NE(side.err.find("neither 'removed' nor 'added'"), std::string::npos) << side.err;
}

TEST(CloseCli, SimulatedMonumentRemeshesWithItsVolume) {
  TempDir dir;
  const std::string model = dir.Sub("s.off");
  const auto simulated = Cli({"simulate", "--scene", "monument-damaged", "--stations", "1",
                              "--grid", "16x8", "-o", dir.Sub("m.ptx"), "--model-out", model});
  ASSERT_EQ(simulated.exit_code, 0) << simulated.err;
  const std::string out = dir.Sub("r.off");
  const auto remeshed = Cli({"remesh", model, "-o", out, "--edge", "0.5", "--json"});
  ASSERT_EQ(remeshed.exit_code, 0) << remeshed.err;
  const nlohmann::json report = nlohmann::json::parse(remeshed.out);
  EXPECT_NEAR(report["volume_in"].get<double>(), 3888, 1e-6);
  EXPECT_LT(std::abs(report["volume_relative_change"].get<double>()), 1e-9);
  EXPECT_GT(report["triangles_out"].get<double>(), 10 * report["triangles_in"].get<double>());
  const auto checked = Cli({"check-solid", out, "--json"});
  ASSERT_EQ(checked.exit_code, 0) << checked.err;
  EXPECT_NEAR(nlohmann::json::parse(checked.out)["signed_volume"].get<double>(), 3888, 3888 * 1e-9);
  // Only near a box: fewer triangles, the same volume.
  const auto local =
      Cli({"remesh", model, "-o", out, "--edge", "0.25", "--box", "0,0,0,3,3,3", "--json"});
  ASSERT_EQ(local.exit_code, 0) << local.err;
  const nlohmann::json boxed = nlohmann::json::parse(local.out);
  EXPECT_LT(boxed["triangles_out"].get<double>(), report["triangles_out"].get<double>());
  EXPECT_LT(std::abs(boxed["volume_relative_change"].get<double>()), 1e-9);
  const auto no_edge = Cli({"remesh", model, "-o", out});
  EXPECT_EQ(no_edge.exit_code, 1);
  EXPECT_NE(no_edge.err.find("give --edge M or --sector S"), std::string::npos) << no_edge.err;
}

}  // namespace
}  // namespace asbuilt
