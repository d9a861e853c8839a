// `asbuilt planes` and `asbuilt lines` as a user runs them: the simulated hall's walls, floor and
// ceiling against the simulator's truth, the lines where they meet, a mesh file and a STEP model
// as the source, and the errors of a bad source.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "algorithms/model/solids/model_export.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;

double Dot(const std::vector<double>& a, const std::vector<double>& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// The hall (tools/simulator/builtin_scenes.cpp) at 720 × 360, one station, with its normals.
class PlanesHall : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    const auto made =
        testing::SimulateScan(*dir_, {.scene = "hall", .grid = "720x360", .visitors = {"normals"}});
    ASSERT_EQ(made.exit_code, 0) << made.err;
    std::ifstream in(dir_->Sub("t.json"));
    truth_ = new nlohmann::json(nlohmann::json::parse(in));
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete truth_;
    dir_ = nullptr;
    truth_ = nullptr;
  }
  // A world plane n·x + d = 0 in the station's scanner frame, its normal towards the scanner.
  static std::pair<std::vector<double>, double> InScanner(std::vector<double> n, double d) {
    const auto& station = (*truth_)["stations"][0];
    const auto t = station["position"].get<std::vector<double>>();
    const auto r = station["rotation"]["matrix"].get<std::vector<std::vector<double>>>();
    std::vector<double> ns(3, 0.0);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k)
        ns[i] += r[k][i] * n[k];  // Rᵀ n
    double ds = d + Dot(n, t);
    if (ds < 0) {
      for (double& x : ns)
        x = -x;
      ds = -ds;
    }
    return {ns, ds};
  }
  static testing::TempDir* dir_;
  static nlohmann::json* truth_;
};
testing::TempDir* PlanesHall::dir_ = nullptr;
nlohmann::json* PlanesHall::truth_ = nullptr;

TEST_F(PlanesHall, FindsTheWallsFloorAndCeilingOfTheTruth) {
  const auto run = Cli({"planes", dir_->Sub("a"), "--scan", "0", "--json", "-o",
                        dir_->Sub("planes.json"), "--progress", "none"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto document = nlohmann::json::parse(run.out);
  std::ifstream in(dir_->Sub("planes.json"));
  EXPECT_EQ(nlohmann::json::parse(in), document);
  EXPECT_EQ(document["source"]["frame"], "scanner");
  EXPECT_EQ(document["parameters"]["p_t_degrees"], 8.0);
  EXPECT_EQ(document["parameters"]["n_r"], 100);
  const auto& planes = document["planes"];
  // The hall's inner faces (builtin_scenes.cpp Hall()): floor z = 0, ceiling z = 12, the long
  // walls y = ±8, the end walls x = 0 and x = 40.
  const struct {
    const char* name;
    std::vector<double> n;
    double d;
  } faces[] = {{"floor", {0, 0, 1}, 0},      {"ceiling", {0, 0, 1}, -12},
               {"south wall", {0, 1, 0}, 8}, {"north wall", {0, 1, 0}, -8},
               {"west wall", {1, 0, 0}, 0},  {"east wall", {1, 0, 0}, -40}};
  for (const auto& face : faces) {
    SCOPED_TRACE(face.name);
    const auto [n, d] = InScanner(face.n, face.d);
    int found = 0;
    for (const auto& p : planes) {
      const auto pn = p["normal"].get<std::vector<double>>();
      if (Dot(pn, n) < std::cos(0.2 * M_PI / 180)) continue;
      if (std::abs(p["offset"].get<double>() - d) > 0.01) continue;
      ++found;
      EXPECT_GT(p["points"].get<std::uint64_t>(), 1000u);
      EXPECT_LT(p["rms"].get<double>(), 0.005);
    }
    EXPECT_EQ(found, 1);  // one wall, one plane: its pieces merged
  }
  EXPECT_EQ(planes[0]["index"], 0);
  EXPECT_GT(document["stats"]["merged"].get<int>(), 0);
}

TEST_F(PlanesHall, LinesWhereTheFloorMeetsTheWalls) {
  const auto run = Cli({"lines", dir_->Sub("a"), "--scan", "0", "--json", "--progress", "none"});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto document = nlohmann::json::parse(run.out);
  const auto& planes = document["planes"];
  const auto [floor_n, floor_d] = InScanner({0, 0, 1}, 0);
  const auto [wall_n, wall_d] = InScanner({0, 1, 0}, -8);
  int floor = -1, wall = -1;
  for (const auto& p : planes) {
    const auto pn = p["normal"].get<std::vector<double>>();
    const double d = p["offset"].get<double>();
    if (Dot(pn, floor_n) > 0.9999 && std::abs(d - floor_d) < 0.01) floor = p["index"];
    if (Dot(pn, wall_n) > 0.9999 && std::abs(d - wall_d) < 0.01) wall = p["index"];
  }
  ASSERT_GE(floor, 0);
  ASSERT_GE(wall, 0);
  int found = 0;
  for (const auto& l : document["lines"]) {
    const int a = l["plane_a"], b = l["plane_b"];
    if (!((a == floor && b == wall) || (a == wall && b == floor))) continue;
    ++found;
    EXPECT_NEAR(l["angle_degrees"].get<double>(), 90, 0.2);
    // Along the wall's foot (x), over half the hall's 40 m (grazing floor and pilasters cut
    // the ends), on the wall and the floor.
    const auto dir = l["direction"].get<std::vector<double>>();
    EXPECT_GT(std::abs(dir[0]), 0.9999);
    EXPECT_GT(l["length"].get<double>(), 20);
    const auto start = l["start"].get<std::vector<double>>();
    EXPECT_NEAR(Dot(start, floor_n) + floor_d, 0, 0.01);
    EXPECT_NEAR(Dot(start, wall_n) + wall_d, 0, 0.01);
  }
  EXPECT_EQ(found, 1);
  EXPECT_GT(document["stats"]["lines_unsupported"].get<int>(), 0);
}

TEST(PlanesCli, MeshFileAndStepModelSources) {
  testing::TempDir dir;
  {  // Two 1 m squares meeting at a right angle along the y axis, 5 cm grids, the edge shared.
    std::ofstream obj(dir.Sub("l.obj"));
    const int n = 20;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i)
        obj << "v " << i / 20.0 << " " << j / 20.0 << " 0\n";
    for (int j = 0; j <= n; ++j)
      for (int i = 1; i <= n; ++i)
        obj << "v 0 " << j / 20.0 << " " << i / 20.0 << "\n";
    const auto a = [&](int i, int j) { return 1 + j * (n + 1) + i; };
    const auto b = [&](int i, int j) {
      return i == 0 ? a(0, j) : 1 + (n + 1) * (n + 1) + j * n + i - 1;
    };
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        obj << "f " << a(i, j) << " " << a(i + 1, j) << " " << a(i + 1, j + 1) << " " << a(i, j + 1)
            << "\n";
        obj << "f " << b(i, j) << " " << b(i, j + 1) << " " << b(i + 1, j + 1) << " " << b(i + 1, j)
            << "\n";
      }
  }
  const auto mesh = Cli({"lines", "--mesh", dir.Sub("l.obj"), "--json"});
  ASSERT_EQ(mesh.exit_code, 0) << mesh.err;
  const auto m = nlohmann::json::parse(mesh.out);
  EXPECT_EQ(m["source"]["frame"], "mesh");
  ASSERT_EQ(m["planes"].size(), 2u);
  ASSERT_EQ(m["lines"].size(), 1u);
  EXPECT_GT(std::abs(m["lines"][0]["direction"][1].get<double>()), 0.9999);
  EXPECT_GT(m["lines"][0]["length"].get<double>(), 0.7);

  Feature box;
  box.id = 1;
  box.geometry = BoxFeature{{0, 0, 1}, {1, 0, 0}, {0, 1, 0}, {4, 3, 2}};
  ASSERT_TRUE(
      ExportModel(std::vector<Feature>{box}, dir.Sub("box.step"), ModelFileFormat::kStep).ok());
  const auto model = Cli({"lines", "--model", dir.Sub("box.step"), "-o", dir.Sub("l.json")});
  ASSERT_EQ(model.exit_code, 0) << model.err;
  EXPECT_NE(model.out.find("12 lines of 6 planes"), std::string::npos) << model.out;
  std::ifstream in(dir.Sub("l.json"));
  const auto l = nlohmann::json::parse(in);
  EXPECT_EQ(l["parameters"]["p_t_degrees"], 3.0);  // seed 001 §5.1's values for models
  EXPECT_EQ(l["parameters"]["n_r"], 200);
  EXPECT_EQ(l["lines"].size(), 12u);
  const auto planes = Cli({"planes", "--model", dir.Sub("box.step")});
  ASSERT_EQ(planes.exit_code, 0) << planes.err;
  EXPECT_NE(planes.out.find("6 planes"), std::string::npos) << planes.out;
}

TEST(PlanesCli, BadSourcesAreErrors) {
  testing::TempDir dir;
  EXPECT_EQ(Cli({"planes"}).exit_code, 1);
  EXPECT_EQ(Cli({"planes", "--mesh", "a.obj", "--model", "b.step"}).exit_code, 1);
  std::ofstream(dir.Sub("bad.off")) << "OFF\n3 1 0\n0 0 0\n1 0 0\n";
  const auto bad = Cli({"planes", "--mesh", dir.Sub("bad.off")});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.off:5:"), std::string::npos) << bad.err;
  EXPECT_EQ(Cli({"planes", "--mesh", dir.Sub("missing.ply")}).exit_code, 2);
  EXPECT_EQ(Cli({"planes", "--mesh", dir.Sub("x.ply"), "--p-t", "95"}).exit_code, 1);  // first
  // A scan without its normals layer.
  const auto made = testing::SimulateScan(dir, {.scene = "targets", .grid = "180x90"});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  const auto none = Cli({"planes", dir.Sub("a"), "--scan", "0"});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("normals"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace asbuilt
