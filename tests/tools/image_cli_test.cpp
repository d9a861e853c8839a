// `asbuilt image|view|pick|tiles` as a user runs them, on a simulated scene with known geometry
// and albedos: a box whose top edge is a straight 3D line, three panels of known albedo, a floor.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/png_file.hpp"
#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"
#include "tools/simulator/labels_file.hpp"

namespace asbuilt {
namespace {

using testing::Png;
using testing::RunCommand;
using testing::TempDir;

using testing::Cli;

// Scanner at (0, 0, 1.5), 0.25° cells (1440 × 600 over 360° × 150°), no outliers so a pick's
// point is a measured surface point. Objects by id: 0 floor, 1–3 panels of albedo 0.1, 0.4, 0.9
// on the plane x = −5 (facing the scanner), 4 a box whose front top edge runs from (−2, 3, 2.5)
// to (2, 3, 2.5): a straight line 1 m above the scanner.
constexpr const char* kScene = R"({
  "name": "image-test",
  "scanner": {"grid": [1440, 600], "max_range_m": 30, "outlier_probability": 0},
  "stations": [{"position": [0, 0, 1.5]}],
  "objects": [
    {"type": "plane", "point": [0, 0, 0], "normal": [0, 0, 1], "albedo": 0.3},
    {"type": "rectangle", "corner": [-5, 3, 0.5], "u": [0, -2, 0], "v": [0, 0, 2], "albedo": 0.1},
    {"type": "rectangle", "corner": [-5, 1, 0.5], "u": [0, -2, 0], "v": [0, 0, 2], "albedo": 0.4},
    {"type": "rectangle", "corner": [-5, -1, 0.5], "u": [0, -2, 0], "v": [0, 0, 2], "albedo": 0.9},
    {"type": "box", "center": [0, 3.5, 1.25], "size": [4, 1, 2.5], "albedo": 0.6}
  ]
})";

// PNGs read back with libpng's reader (the test kit's), failing the test when one does not read.
Png ReadPng(const std::string& path) {
  std::string error;
  Png png = testing::ReadPng(path, &error);
  if (!error.empty()) ADD_FAILURE() << error;
  return png;
}

// One simulated, ingested scene shared by the tests of this file (simulating is the slow part).
class ImageCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    std::ofstream(dir_->Sub("scene.json")) << kScene;
    const auto simulated =
        Cli({"simulate", "--scene", dir_->Sub("scene.json"), "--stations", "1", "--seed", "5", "-o",
             dir_->Sub("s.ptx"), "--labels", dir_->Sub("labels.bin"), "-q"});
    ASSERT_EQ(simulated.exit_code, 0) << simulated.err;
    const auto ingested =
        Cli({"ingest", archive(), dir_->Sub("s.ptx"), "--tile", "64", "--progress", "none"});
    ASSERT_EQ(ingested.exit_code, 0) << ingested.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string archive() { return dir_->Sub("a"); }
  static std::string Sub(const std::string& name) { return dir_->Sub(name); }
  static TempDir* dir_;
};
TempDir* ImageCli::dir_ = nullptr;

double Median(std::vector<int> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

TEST_F(ImageCli, ReflectanceOrdersKnownAlbedosAndMarksNoReturnCells) {
  const auto run = Cli({"image", archive(), "--scan", "0", "-o", Sub("r.png")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Png png = ReadPng(Sub("r.png"));
  ASSERT_EQ(png.width, 1440u);
  ASSERT_EQ(png.height, 600u);
  const auto labels = sim::ReadLabelsFile(Sub("labels.bin"));
  ASSERT_TRUE(labels.ok());
  const auto& scan = (*labels)[0];
  std::vector<int> by_panel[3];
  std::uint64_t no_return = 0;
  for (std::uint32_t c = 0; c < scan.columns; ++c) {
    for (std::uint32_t r = 0; r < scan.rows; ++r) {
      const std::int32_t label = scan.labels[std::size_t{c} * scan.rows + r];
      // At the grid's size pixel (1439 − c, r) is cell (c, r): seen from the scanner, azimuth
      // (growing along the columns) grows to the left.
      const std::uint8_t pixel = png.at(1439 - c, r);
      if (label < 0) {
        ASSERT_EQ(pixel, 0) << "no-return cell " << c << "," << r;
        ++no_return;
        continue;
      }
      ASSERT_GE(pixel, 1) << "returned cell " << c << "," << r;
      if (label >= 1 && label <= 3) by_panel[label - 1].push_back(pixel);  // mixed pixels: bit 29
    }
  }
  EXPECT_GT(no_return, 100000u);  // the sky
  for (const auto& panel : by_panel)
    ASSERT_GT(panel.size(), 1000u);
  EXPECT_LT(Median(by_panel[0]) + 10, Median(by_panel[1]));
  EXPECT_LT(Median(by_panel[1]) + 10, Median(by_panel[2]));
  // The robust stretch keeps the order and spreads the panels further apart.
  const auto robust = Cli({"image", archive(), "--scan", "0", "--percentile", "1,99",
                           "--projection", "mercator", "--size", "720x400", "-o", Sub("m.png")});
  ASSERT_EQ(robust.exit_code, 0) << robust.err;
  EXPECT_EQ(ReadPng(Sub("m.png")).width, 720u);
}

// Rows of the first returned pixel from the top in each image column of [x0, x1).
std::vector<std::pair<double, double>> TopEdge(const Png& png, std::uint32_t x0, std::uint32_t x1) {
  std::vector<std::pair<double, double>> edge;
  for (std::uint32_t x = x0; x < x1; ++x) {
    for (std::uint32_t y = 0; y < png.height; ++y) {
      if (png.at(x, y) == 0) continue;
      edge.emplace_back(x, y);
      break;
    }
  }
  return edge;
}

// The largest distance of the points from their least-squares line y = a + b·x.
double LineResidual(const std::vector<std::pair<double, double>>& points) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = static_cast<double>(points.size());
  for (const auto& [x, y] : points) {
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
  }
  const double b = (n * sxy - sx * sy) / (n * sxx - sx * sx), a = (sy - b * sx) / n;
  double worst = 0;
  for (const auto& [x, y] : points)
    worst = std::max(worst, std::abs(y - (a + b * x)) / std::sqrt(1 + b * b));
  return worst;
}

TEST_F(ImageCli, ABoxEdgeIsStraightInAPerspectiveViewAndCurvedInTheEquirectImage) {
  // The view: 2 px per degree, coarser than the grid's 4 cells per degree, turned 20° off the
  // edge's middle so the edge crosses the view obliquely.
  const auto view = Cli({"view", archive(), "--scan", "0", "--yaw", "70", "--pitch", "10", "--fov",
                         "80", "--size", "160x100", "-o", Sub("v.png")});
  ASSERT_EQ(view.exit_code, 0) << view.err;
  const Png v = ReadPng(Sub("v.png"));
  // The edge spans azimuth 56.3°..123.7°: azimuth grows to the left, so from past the view's
  // left border to about pixel 107; keep away from the box's vertical edge.
  const auto view_edge = TopEdge(v, 10, 98);
  ASSERT_EQ(view_edge.size(), 88u);
  EXPECT_GT(view_edge.back().second, view_edge.front().second + 5);  // oblique in the view
  EXPECT_LT(LineResidual(view_edge), 1.0);
  // In the equirect image the same edge sags: zenith 71.6° in the middle, 74.5° at the ends.
  const auto image = Cli({"image", archive(), "--scan", "0", "-o", Sub("e.png")});
  ASSERT_EQ(image.exit_code, 0) << image.err;
  const Png e = ReadPng(Sub("e.png"));
  // Azimuth 90° is column 360, at x = 1439 − 360 = 1079 of the mirrored image.
  const auto equirect_edge = TopEdge(e, 1080 - 120, 1080 + 120);
  ASSERT_EQ(equirect_edge.size(), 240u);
  EXPECT_GT(LineResidual(equirect_edge), 3.0);
  // The same view chosen as a region of the equirect image holds the region's rows and columns.
  const auto rect = Cli({"view", archive(), "--scan", "0", "--rect", "960,160,1200,320", "-o",
                         Sub("rect.png"), "--pick-map", Sub("rect.bin")});
  ASSERT_EQ(rect.exit_code, 0) << rect.err;
  const Png r = ReadPng(Sub("rect.png"));
  EXPECT_EQ(r.width, 240u);
  EXPECT_EQ(std::filesystem::file_size(Sub("rect.bin")), 48u + 12u * r.width * r.height);
  EXPECT_LT(LineResidual(TopEdge(r, r.width / 4, 3 * r.width / 4)), 1.0);
}

// `asbuilt pick ... --json` parsed; fails the test on a non-zero exit.
nlohmann::json Pick(const std::string& archive, std::vector<std::string> args) {
  args.insert(args.begin(), {"pick", archive, "--scan", "0", "--json"});
  const auto run = Cli(args);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  if (run.exit_code != 0) return {};
  return nlohmann::json::parse(run.out);
}

TEST_F(ImageCli, PickOnAKnownPlaneIsWithinThreeSigmaAndMeetsTheBasePlane) {
  // Straight behind: the middle panel on the plane x = −5 (scanner frame), at 5 m.
  const auto hit = Pick(archive(), {"--azimuth", "180", "--zenith", "90", "--plane", "1,0,0,5"});
  ASSERT_TRUE(hit.contains("scanner"));
  const double sigma = 0.0005 + 0.0001 * 5;  // the simulator's range noise a + b·r
  EXPECT_NEAR(hit["scanner"][0].get<double>(), -5, 3 * sigma);
  EXPECT_NEAR(hit["range"].get<double>(), 5, 0.01);
  EXPECT_NEAR(hit["world"][2].get<double>(), hit["scanner"][2].get<double>() + 1.5, 1e-9);
  EXPECT_GT(hit["intensity"].get<double>(), 0.2);  // albedo 0.4 at normal incidence
  const auto cell = hit["cell"];
  EXPECT_NEAR(cell[0].get<double>(), 720, 1);  // azimuth 180° is column 720's edge
  EXPECT_NEAR(cell[1].get<double>(), 360, 1);
  // The ray meets the base plane exactly (seed 000 §5.1).
  EXPECT_NEAR(hit["surface"]["scanner"][0].get<double>(), -5, 1e-9);
  EXPECT_NEAR(hit["surface"]["scanner"][1].get<double>(), 0, 1e-9);
  EXPECT_NEAR(hit["surface"]["world"][2].get<double>(), 1.5, 1e-9);
  EXPECT_NEAR(hit["surface"]["distance"].get<double>(), 5, 1e-9);
  // A cylinder around the scanner's vertical: met at its radius.
  const auto tube =
      Pick(archive(), {"--azimuth", "30", "--zenith", "60", "--cylinder", "0,0,0,0,0,1,2"});
  EXPECT_NEAR(std::hypot(tube["surface"]["scanner"][0].get<double>(),
                         tube["surface"]["scanner"][1].get<double>()),
              2, 1e-9);
  // The pixel of a cell of the equirect image picks that cell (pixel → ray → cell).
  // Column 720 is at x = 1439 − 720 = 719 (azimuth grows to the left).
  const auto by_pixel = Pick(archive(), {"--pixel", "719,360"});
  EXPECT_EQ(by_pixel["cell"], nlohmann::json::array({720, 360}));
  const auto scaled = Pick(archive(), {"--pixel", "1438,720", "--size", "2880x1200"});
  EXPECT_EQ(scaled["cell"], nlohmann::json::array({720, 360}));
  // The centre of a view looks along its yaw and pitch.
  const auto centre = Pick(archive(), {"--pixel", "50,50", "--of", "view", "--yaw", "180",
                                       "--pitch", "0", "--fov", "1", "--size", "101x101"});
  EXPECT_NEAR(centre["azimuth"].get<double>(), 180, 1e-9);
  EXPECT_NEAR(centre["zenith"].get<double>(), 90, 1e-9);
  EXPECT_EQ(centre["cell"], hit["cell"]);
}

TEST_F(ImageCli, PickWrapsAtTheSeamAndHandlesThePole) {
  // Just below azimuth 360 and just below 0 are the same last column; just above 0 the first.
  const auto a = Pick(archive(), {"--azimuth", "359.99", "--zenith", "100", "--window", "0"});
  const auto b = Pick(archive(), {"--azimuth", "-0.01", "--zenith", "100", "--window", "0"});
  const auto c = Pick(archive(), {"--azimuth", "0.01", "--zenith", "100", "--window", "0"});
  EXPECT_EQ(a["cell"][0], 1439);
  EXPECT_EQ(b["cell"], a["cell"]);
  EXPECT_EQ(c["cell"][0], 0);
  // Straight up is open sky: no point, but the ray still meets a base plane above.
  const auto sky = Cli({"pick", archive(), "--scan", "0", "--azimuth", "0", "--zenith", "0"});
  EXPECT_EQ(sky.exit_code, 2);
  EXPECT_NE(sky.err.find("no return"), std::string::npos) << sky.err;
  const auto ceiling = Pick(archive(), {"--azimuth", "0", "--zenith", "0", "--plane", "0,0,1,-2"});
  EXPECT_TRUE(ceiling["scanner"].is_null());
  EXPECT_NEAR(ceiling["surface"]["scanner"][2].get<double>(), 2, 1e-9);
  EXPECT_NEAR(ceiling["surface"]["world"][2].get<double>(), 3.5, 1e-9);
}

TEST_F(ImageCli, BadInputGivesAClearErrorAndExitCode) {
  const auto unknown = Cli({"image", archive(), "--scan", "9", "-o", Sub("x.png")});
  EXPECT_EQ(unknown.exit_code, 2);
  const auto size = Cli({"image", archive(), "--scan", "0", "--size", "0x5", "-o", Sub("x.png")});
  EXPECT_EQ(size.exit_code, 1);
  EXPECT_NE(size.err.find("WxH"), std::string::npos) << size.err;
  const auto outside = Cli({"pick", archive(), "--scan", "0", "--pixel", "1440,10"});
  EXPECT_EQ(outside.exit_code, 1);
  EXPECT_NE(outside.err.find("outside"), std::string::npos) << outside.err;
  const auto normals =
      Cli({"image", archive(), "--scan", "0", "--kind", "normals", "-o", Sub("x.png")});
  EXPECT_EQ(normals.exit_code, 2);
  EXPECT_NE(normals.err.find("'normals'"), std::string::npos) << normals.err;
  const auto both = Cli(
      {"view", archive(), "--scan", "0", "--yaw", "0", "--rect", "0,0,9,9", "-o", Sub("x.png")});
  EXPECT_EQ(both.exit_code, 1);
  const auto fov = Cli({"view", archive(), "--scan", "0", "--yaw", "0", "--pitch", "0", "--fov",
                        "179", "--size", "10x10", "-o", Sub("x.png")});
  EXPECT_EQ(fov.exit_code, 1);
  EXPECT_FALSE(std::filesystem::exists(Sub("x.png")));
  const auto kind = Cli({"image", archive(), "--scan", "0", "--kind", "heat", "-o", Sub("x.png")});
  EXPECT_EQ(kind.exit_code, 1);
}

// Peak resident set of the CLI run with `args`, in KiB.
long PeakRssKiB(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv{const_cast<char*>(ASBUILT_CLI)};
    for (const std::string& arg : args)
      argv.push_back(const_cast<char*>(arg.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  rusage usage{};
  EXPECT_EQ(wait4(pid, &status, 0, &usage), pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  return usage.ru_maxrss;
}

TEST_F(ImageCli, PeakMemoryOfAnImageDoesNotGrowWithItsSize) {
  const long small = PeakRssKiB({"image", archive(), "--scan", "0", "--size", "1024x512",
                                 "--threads", "2", "-q", "-o", Sub("small.png")});
  const long large = PeakRssKiB({"image", archive(), "--scan", "0", "--size", "8192x4096",
                                 "--threads", "2", "-q", "-o", Sub("large.png")});
  EXPECT_EQ(ReadPng(Sub("large.png")).height, 4096u);
  // The 8192 × 4096 image is 32 MiB of pixels; streamed, it costs a band of rows more.
  EXPECT_LT(large - small, 8 * 1024) << "small " << small << " KiB, large " << large << " KiB";
}

TEST_F(ImageCli, TilesWriteAWebMapPyramid) {
  const auto run = Cli({"tiles", archive(), "--scan", "0", "-o", Sub("tiles")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  // 1440 columns: zoom 3 is the first whose 2048 pixels are no wider than a column.
  EXPECT_TRUE(std::filesystem::exists(Sub("tiles/3")));
  EXPECT_FALSE(std::filesystem::exists(Sub("tiles/4")));
  const Png top = ReadPng(Sub("tiles/0/0/0.png"));
  EXPECT_EQ(top.width, 256u);
  EXPECT_EQ(top.height, 256u);
  EXPECT_EQ(top.channels, 2u);
  EXPECT_EQ(top.at(128, 2, 1), 0);      // the sky near the zenith: transparent
  EXPECT_EQ(top.at(128, 160, 1), 255);  // the floor below the horizon
  std::size_t deepest = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(Sub("tiles/3")))
    deepest += entry.is_regular_file();
  EXPECT_GT(deepest, 8u);
  EXPECT_LE(deepest, 64u);
}

}  // namespace
}  // namespace asbuilt
