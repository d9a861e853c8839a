// `asbuilt fit` and `export-mesh --region` as a user runs them: a simulated NPS 8 pipe in front
// of a wall, split by a flange, seen from 4 m.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::RunCommand;
using testing::TempDir;

using testing::Cli;
using testing::SimulateScan;

// Pipe along x at y = 4, z = 1.5 (the scanner's height), radius of NPS 8 (ASME B36.10M OD
// 219.075 mm); a flange (r = 171.45 mm) at x = 0; a wall at y = 6 and the floor.
constexpr const char* kScene = R"({
  "name": "fit-test",
  "scanner": {"grid": [2880, 1200], "max_range_m": 30},
  "stations": [{"position": [0, 0, 1.5]}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "albedo": 0.3},
    {"type": "plane", "point": [0, 6, 0], "normal": [0, -1, 0], "albedo": 0.5},
    {"type": "cylinder", "start": [-4, 4, 1.5], "end": [4, 4, 1.5], "radius": 0.1095375},
    {"type": "flange", "start": [-0.015, 4, 1.5], "end": [0.015, 4, 1.5], "radius": 0.17145}
  ]
})";

// x of every vertex of a binary PLY written by export-mesh.
std::vector<double> PlyX(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream all;
  all << in.rdbuf();
  const std::string bytes = all.str();
  const std::size_t body = bytes.find("end_header\n") + 11;
  const std::size_t at = bytes.find("element vertex ");
  const std::size_t count = std::stoul(bytes.substr(at + 15));
  std::vector<double> x(count);
  for (std::size_t i = 0; i < count; ++i)
    std::memcpy(&x[i], bytes.data() + body + 28 * i, 8);
  return x;
}

class FitCli : public ::testing::Test {
 protected:
  void SetUp() override {
    std::ofstream(dir.Sub("scene.json")) << kScene;
    ASSERT_EQ(SimulateScan(dir, {.scene = dir.Sub("scene.json"), .visitors = {"mesh"}}).exit_code,
              0);
  }
  TempDir dir;
};

TEST_F(FitCli, PipeFitSnapsToNps8AndGrowsUpToTheFlange) {
  // Towards (−1.5, 4, 1.5): azimuth atan2(4, −1.5) = 110.56°, zenith 90°.
  const auto left = Cli({"fit", dir.Sub("a"), "--scan", "0", "--seed-direction", "110.56,90",
                         "--standard", "ansi", "--json", "--save-region", dir.Sub("left.bin")});
  ASSERT_EQ(left.exit_code, 0) << left.err;
  const auto j = nlohmann::json::parse(left.out);
  EXPECT_EQ(j["type"], "cylinder");  // chosen by auto
  EXPECT_EQ(j["standard"]["name"], "NPS 8");
  EXPECT_DOUBLE_EQ(j["standard"]["outer_diameter"].get<double>(), 0.219075);
  EXPECT_DOUBLE_EQ(j["radius"].get<double>(), 0.219075 / 2);  // the snapped refit
  EXPECT_NEAR(j["free"]["radius"].get<double>(), 0.1095375, 0.001);
  const auto axis = j["axis_dir"];
  EXPECT_GT(std::abs(axis[0].get<double>()), std::cos(0.5 * M_PI / 180));
  EXPECT_NEAR(j["axis_point"][1].get<double>(), 4.0, 0.002);
  EXPECT_NEAR(j["axis_point"][2].get<double>(), 0.0, 0.002);  // scanner frame: z up from 1.5 m
  EXPECT_GT(j["tiles_loaded"].get<int>(), 0);
  EXPECT_GT(j["vertices"].get<int>(), 2000);
  // Where the points end along the axis: at the flange and far along the pipe, in x.
  ASSERT_TRUE(j.contains("axial_extent"));
  std::vector<double> ends;
  for (const auto& h : j["axial_extent"])
    ends.push_back(j["axis_point"][0].get<double>() + h.get<double>() * axis[0].get<double>());
  std::sort(ends.begin(), ends.end());
  EXPECT_NEAR(ends[1], -0.015, 0.03);
  EXPECT_LT(ends[0], -3.0);
  // A pipe made from the fit is cut there (model from-fit takes a fit's JSON as a detection's).
  std::ofstream(dir.Sub("left.json")) << left.out;
  const auto pipe = Cli({"model", dir.Sub("a"), "from-fit", "--surface", dir.Sub("left.json"),
                         "--as", "pipe", "--json"});
  ASSERT_EQ(pipe.exit_code, 0) << pipe.err;
  const auto made = nlohmann::json::parse(pipe.out)["features"][0];
  EXPECT_EQ(made["type"], "pipe");
  EXPECT_EQ(made["standard"]["size"], "NPS 8");
  // Its source counts the fit's inliers (the points it was made from).
  ASSERT_EQ(made["sources"].size(), 1u);
  EXPECT_EQ(made["sources"][0]["points"].get<std::uint64_t>(),
            nlohmann::json::parse(left.out)["inliers"].get<std::uint64_t>());

  // The region's mesh: the pipe left of the flange only.
  ASSERT_EQ(Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "--region", dir.Sub("left.bin"), "-o",
                 dir.Sub("left.ply")})
                .exit_code,
            0);
  const auto x = PlyX(dir.Sub("left.ply"));
  ASSERT_GT(x.size(), 2000u);
  EXPECT_LT(*std::max_element(x.begin(), x.end()), -0.014);  // stops at the flange
  EXPECT_LT(*std::min_element(x.begin(), x.end()), -3.0);    // reaches far along the pipe

  // The other piece beyond the flange: the same surface type and size, a separate region.
  const auto right = Cli({"fit", dir.Sub("a"), "--scan", "0", "--seed-direction", "69.44,90",
                          "--standard", "ansi", "--json", "--save-region", dir.Sub("right.bin")});
  ASSERT_EQ(right.exit_code, 0) << right.err;
  const auto k = nlohmann::json::parse(right.out);
  EXPECT_EQ(k["type"], "cylinder");
  EXPECT_EQ(k["standard"]["name"], "NPS 8");
  ASSERT_EQ(Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "--region", dir.Sub("right.bin"), "-o",
                 dir.Sub("right.ply")})
                .exit_code,
            0);
  const auto xr = PlyX(dir.Sub("right.ply"));
  EXPECT_GT(*std::min_element(xr.begin(), xr.end()), 0.014);
}

TEST_F(FitCli, OverTheLatticeThePipeGrowsUpToTheFlangeAndSnapsToo) {
  // Without the normals layer the lattice growth is refused; with it, the same pipe piece.
  const std::vector<std::string> fit = {
      "fit",    dir.Sub("a"),    "--scan",           "0",       "--seed-direction", "110.56,90",
      "--type", "cylinder",      "--over",           "lattice", "--standard",       "ansi",
      "--json", "--save-region", dir.Sub("left.bin")};
  const auto refused = Cli(fit);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("normals"), std::string::npos) << refused.err;
  ASSERT_EQ(Cli({"normals", dir.Sub("a"), "-q"}).exit_code, 0);
  const auto left = Cli(fit);
  ASSERT_EQ(left.exit_code, 0) << left.err;
  const auto j = nlohmann::json::parse(left.out);
  EXPECT_EQ(j["standard"]["name"], "NPS 8");
  EXPECT_NEAR(j["free"]["radius"].get<double>(), 0.1095375, 0.001);
  EXPECT_GT(std::abs(j["axis_dir"][0].get<double>()), std::cos(0.5 * M_PI / 180));
  EXPECT_GT(j["vertices"].get<int>(), 2000);
  ASSERT_EQ(Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "--region", dir.Sub("left.bin"), "-o",
                 dir.Sub("left.ply")})
                .exit_code,
            0);
  const auto x = PlyX(dir.Sub("left.ply"));
  ASSERT_GT(x.size(), 2000u);
  EXPECT_LT(*std::max_element(x.begin(), x.end()), -0.014);  // stops at the flange
  EXPECT_LT(*std::min_element(x.begin(), x.end()), -3.0);    // reaches far along the pipe
  // Without --type, auto over the lattice takes the same pipe for a cylinder.
  auto no_type = fit;
  no_type.erase(no_type.begin() + 6, no_type.begin() + 8);
  const auto automatic = Cli(no_type);
  ASSERT_EQ(automatic.exit_code, 0) << automatic.err;
  const auto a = nlohmann::json::parse(automatic.out);
  EXPECT_EQ(a["type"], "cylinder");
  EXPECT_EQ(a["standard"]["name"], "NPS 8");
}

TEST_F(FitCli, WallIsAPlaneAndBadSeedsAreUsageErrors) {
  // Straight ahead at the wall above the pipe: azimuth 90°, 20° above the horizon.
  const auto wall = Cli({"fit", dir.Sub("a"), "--scan", "0", "--seed-direction", "90,70",
                         "--radius-deg", "1", "--json"});
  ASSERT_EQ(wall.exit_code, 0) << wall.err;
  const auto j = nlohmann::json::parse(wall.out);
  EXPECT_EQ(j["type"], "plane");
  EXPECT_NEAR(std::abs(j["normal"][1].get<double>()), 1.0, 1e-4);
  EXPECT_NEAR(std::abs(j["offset"].get<double>()), 6.0, 0.001);
  EXPECT_EQ(Cli({"fit", dir.Sub("a"), "--scan", "0"}).exit_code, 1);  // no seed
  EXPECT_EQ(Cli({"fit", dir.Sub("a"), "--scan", "0", "--seed-rect", "5,5,1,1"}).exit_code, 1);
  EXPECT_EQ(Cli({"fit", dir.Sub("a"), "--scan", "0", "--seed-pixel", "10,10", "--type", "blob"})
                .exit_code,
            1);
  std::ofstream(dir.Sub("bad.bin")) << "not a region";
  const auto bad = Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "--region", dir.Sub("bad.bin"),
                        "-o", dir.Sub("x.ply")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.bin"), std::string::npos) << bad.err;
}

TEST_F(FitCli, AFitWithoutASurfaceUnderItsSeedIsAnErrorThatSaysWhy) {
  // Straight up: the sky, no return anywhere near, however far the seed is grown.
  const auto sky = Cli({"fit", dir.Sub("a"), "--scan", "0", "--seed-direction", "90,2",
                        "--radius-deg", "0.2", "--json"});
  EXPECT_EQ(sky.exit_code, 2) << sky.out << sky.err;
  EXPECT_NE(sky.err.find("tried seeds up to 8 times the radius"), std::string::npos) << sky.err;
  EXPECT_TRUE(sky.out.empty()) << sky.out;
}

TEST_F(FitCli, ASnapThatFindsNoSizeSaysTheNearestAndTheToleranceWidensIt) {
  // The pipe (NPS 8, 219.1 mm) fitted as a cylinder and snapped to JIS, whose nearest size is
  // 200A at 216.3 mm: 2.8 mm away, inside 3 mm plus the fit's uncertainty; a 1 mm tolerance
  // snaps nothing and says so.
  const auto tight =
      Cli({"fit", dir.Sub("a"), "--scan", "0", "--seed-direction", "110.56,90", "--radius-deg", "1",
           "--type", "cylinder", "--standard", "jis", "--snap-tolerance", "0.0001", "--json"});
  ASSERT_EQ(tight.exit_code, 0) << tight.err;
  const auto j = nlohmann::json::parse(tight.out);
  EXPECT_TRUE(j["standard"].is_null());
  EXPECT_EQ(j["nearest_standard"]["name"], "200A");
  EXPECT_NE(j["no_standard"].get<std::string>().find("nearest JIS G 3452 200A"), std::string::npos)
      << j["no_standard"];
  const auto text =
      Cli({"fit", dir.Sub("a"), "--scan", "0", "--seed-direction", "110.56,90", "--radius-deg", "1",
           "--type", "cylinder", "--standard", "jis", "--snap-tolerance", "0.0001"});
  EXPECT_NE(text.out.find("no size within"), std::string::npos) << text.out;
  const auto wide =
      Cli({"fit", dir.Sub("a"), "--scan", "0", "--seed-direction", "110.56,90", "--radius-deg", "1",
           "--type", "cylinder", "--standard", "jis", "--snap-tolerance", "0.004", "--json"});
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  EXPECT_EQ(nlohmann::json::parse(wide.out)["standard"]["name"], "200A");
}

TEST_F(FitCli, PickMeetsTheSurfaceAFitWroteToAFile) {
  const auto wall = Cli({"fit", dir.Sub("a"), "--scan", "0", "--seed-direction", "90,70",
                         "--radius-deg", "1", "--json"});
  ASSERT_EQ(wall.exit_code, 0) << wall.err;
  std::ofstream(dir.Sub("wall.json")) << wall.out;
  const auto pick = Cli({"pick", dir.Sub("a"), "--scan", "0", "--azimuth", "90", "--zenith", "80",
                         "--surface", dir.Sub("wall.json"), "--json"});
  ASSERT_EQ(pick.exit_code, 0) << pick.err;
  const auto j = nlohmann::json::parse(pick.out);
  // The wall y = 6 (scanner at the origin of its frame): the ray meets it at y = 6.
  EXPECT_NEAR(j["surface"]["scanner"][1].get<double>(), 6, 0.002);
  // A detection file needs --primitive; a missing file is bad input naming it.
  std::ofstream(dir.Sub("detect.json")) << R"({"scans": [{"scan": 0, "primitives": []}]})";
  const auto unchosen = Cli({"pick", dir.Sub("a"), "--scan", "0", "--azimuth", "90", "--zenith",
                             "80", "--surface", dir.Sub("detect.json")});
  EXPECT_EQ(unchosen.exit_code, 2);
  EXPECT_NE(unchosen.err.find("--primitive"), std::string::npos) << unchosen.err;
  const auto missing = Cli({"pick", dir.Sub("a"), "--scan", "0", "--azimuth", "90", "--zenith",
                            "80", "--surface", dir.Sub("none.json")});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("none.json"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace asbuilt
