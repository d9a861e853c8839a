// An organized cloud from a camera (a depth or stereo camera's PCD) is a lattice of its pixels:
// ingest finds its pinhole camera, and mesh, image, view and pick work in its rows and columns
// (issue 19, "Organized and other clouds"). A synthetic camera gives exact truth; the real
// table_scene_mug PCD is tried as a user would.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/ingest/pipeline/pinhole_estimate.hpp"
#include "storage/archive_meta.hpp"
#include "tests/support/png_file.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::ReadPng;
using testing::TempDir;

constexpr int kWidth = 64, kHeight = 48;
constexpr double kFx = 60, kFy = 62, kCx = 31.5, kCy = 23.25;

// The camera's picture: a wall 3 m away, a box 2 m away in the top-left (columns < 20, rows <
// 16) that is bright, no return where (c + r) % 17 == 0.
bool InBox(int c, int r) {
  return c < 20 && r < 16;
}
bool Returns(int c, int r) {
  return (c + r) % 17 != 0;
}

// An ASCII organized PCD of that picture; `shuffled` swaps the halves of every other row, so
// that no pinhole camera fits the cells.
void WriteCameraPcd(const std::string& path, bool shuffled = false) {
  std::ofstream out(path);
  out << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n"
         "COUNT 1 1 1 1\nWIDTH "
      << kWidth << "\nHEIGHT " << kHeight << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS "
      << kWidth * kHeight << "\nDATA ascii\n";
  char line[160];
  for (int r = 0; r < kHeight; ++r)
    for (int i = 0; i < kWidth; ++i) {
      const int c = shuffled && r % 2 ? (i + kWidth / 2) % kWidth : i;
      if (!Returns(c, r)) {
        out << "nan nan nan nan\n";
        continue;
      }
      const double z = InBox(c, r) ? 2 : 3;
      std::snprintf(line, sizeof line, "%.7f %.7f %.7f %.2f\n", z * (c - kCx) / kFx,
                    z * (r - kCy) / kFy, z, InBox(c, r) ? 0.9 : 0.2);
      out << line;
    }
}

ScanInfo OnlyScan(const std::string& archive) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  const auto scans = ReadScans(*store).value();
  EXPECT_EQ(scans.size(), 1u);
  return scans.front();
}

class CameraCloud : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir();
    WriteCameraPcd(dir_->Sub("camera.pcd"));
    const auto ingest = Cli({"ingest", Archive(), dir_->Sub("camera.pcd"), "--progress", "none"});
    ASSERT_EQ(ingest.exit_code, 0) << ingest.err;
  }
  static void TearDownTestSuite() { delete dir_; }
  static std::string Archive() { return dir_->Sub("a"); }
  static std::string Sub(const std::string& name) { return dir_->Sub(name); }
  static TempDir* dir_;
};
TempDir* CameraCloud::dir_ = nullptr;

TEST_F(CameraCloud, IngestFindsThePinholeCameraOfTheCells) {
  const ScanInfo scan = OnlyScan(Archive());
  ASSERT_TRUE(scan.camera.has_value());
  EXPECT_NEAR(scan.camera->fx, kFx, 1e-3);
  EXPECT_NEAR(scan.camera->fy, kFy, 1e-3);
  EXPECT_NEAR(scan.camera->cx, kCx, 1e-3);
  EXPECT_NEAR(scan.camera->cy, kCy, 1e-3);
  EXPECT_LT(scan.camera->rms, 0.01);
  // Its world coordinates are the file's (the scanner frame is the camera's, turned z-up).
  ASSERT_TRUE(scan.stats.has_bbox);
  EXPECT_NEAR(scan.stats.bbox_world[2], 2, 1e-3);    // nearest z: the box
  EXPECT_NEAR(scan.stats.bbox_world[5], 3, 1e-3);    // farthest: the wall
  EXPECT_NEAR(scan.stats.bbox_scanner[0], 2, 1e-3);  // x is the optical axis
  EXPECT_NEAR(scan.stats.bbox_scanner[3], 3, 1e-3);
}

TEST_F(CameraCloud, ImageIsTheCamerasPictureCellForPixel) {
  const auto image = Cli({"image", Archive(), "--scan", "0", "--size", "64x48", "--percentile",
                          "0,100", "-o", Sub("i.png")});
  ASSERT_EQ(image.exit_code, 0) << image.err;
  const auto png = ReadPng(Sub("i.png"));
  ASSERT_EQ(png.width, 64u);
  ASSERT_EQ(png.height, 48u);
  int checked = 0;
  for (int r = 0; r < kHeight; ++r)
    for (int c = 0; c < kWidth; ++c) {
      if (!Returns(c, r)) continue;
      const int grey = png.at(static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(r));
      if (InBox(c, r))
        EXPECT_GT(grey, 200) << c << "," << r;
      else
        EXPECT_LT(grey, 60) << c << "," << r;
      ++checked;
    }
  EXPECT_GT(checked, 2800);
  // Its default size keeps the picture's aspect (fx, fy: pixels of slightly different angles).
  ASSERT_EQ(Cli({"image", Archive(), "--scan", "0", "-o", Sub("d.png")}).exit_code, 0);
  const auto fallback = ReadPng(Sub("d.png"));
  EXPECT_EQ(fallback.width, 64u);
  EXPECT_NEAR(fallback.height, 48.0 * kFx / kFy, 1.0);
}

TEST_F(CameraCloud, PickOnThePictureGivesTheCellUnderThePixel) {
  for (const auto& [c, r] : {std::pair{5, 5}, std::pair{40, 30}, std::pair{63, 0}}) {
    const auto pick = Cli({"pick", Archive(), "--scan", "0", "--pixel",
                           std::to_string(c) + "," + std::to_string(r), "--size", "64x48",
                           "--window", "0", "--json"});
    ASSERT_EQ(pick.exit_code, 0) << pick.err;
    const auto json = nlohmann::json::parse(pick.out);
    ASSERT_FALSE(json["cell"].is_null()) << pick.out;
    EXPECT_EQ(json["cell"][0].get<int>(), c);
    EXPECT_EQ(json["cell"][1].get<int>(), r);
    const double z = InBox(c, r) ? 2 : 3;
    EXPECT_NEAR(json["world"][0].get<double>(), z * (c - kCx) / kFx, 1e-3);
    EXPECT_NEAR(json["world"][1].get<double>(), z * (r - kCy) / kFy, 1e-3);
    EXPECT_NEAR(json["world"][2].get<double>(), z, 1e-3);
  }
}

TEST_F(CameraCloud, MeshJoinsNeighbouringPixelsAndCutsAtTheBoxEdge) {
  const auto mesh = Cli({"mesh", Archive(), "--progress", "none"});
  ASSERT_EQ(mesh.exit_code, 0) << mesh.err;
  const auto exported = Cli({"export-mesh", Archive(), "--scan", "0", "-o", Sub("m.ply")});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  std::ifstream ply(Sub("m.ply"), std::ios::binary);
  long faces = -1;
  for (std::string line; std::getline(ply, line) && line != "end_header";)
    if (line.rfind("element face ", 0) == 0) faces = std::stol(line.substr(13));
  // 2·63·47 = 5922 triangles in the picture; those at a missing return (6 each) or across the
  // 1 m step from the box to the wall are left out.
  EXPECT_GT(faces, 4000);
  EXPECT_LT(faces, 5922 - 2 * 15);
}

TEST_F(CameraCloud, ViewAlongTheOpticalAxisShowsThePictureUpright) {
  const auto view = Cli({"view", Archive(), "--scan", "0", "--yaw", "0", "--pitch", "0", "--fov",
                         "60", "--size", "120x90", "--percentile", "0,100", "-o", Sub("v.png")});
  ASSERT_EQ(view.exit_code, 0) << view.err;
  const auto png = ReadPng(Sub("v.png"));
  ASSERT_EQ(png.width, 120u);
  // The box is up and to the left of the optical axis.
  const auto ray_pixel = [](int c, int r) {
    const double u = (c - kCx) / kFx, v = (r - kCy) / kFy;
    const double f = 60 / std::tan(30 * 3.14159265358979 / 180);  // view pixels per unit
    return std::pair{static_cast<std::uint32_t>(60 + f * u),
                     static_cast<std::uint32_t>(45 + f * v)};
  };
  const auto [bx, by] = ray_pixel(8, 6);
  const auto [wx, wy] = ray_pixel(50, 36);
  EXPECT_GT(png.at(bx, by), 200);
  EXPECT_LT(png.at(wx, wy), 60);
}

TEST_F(CameraCloud, TilesSayAPictureHasNoWebMap) {
  const auto tiles = Cli({"tiles", Archive(), "--scan", "0", "-o", Sub("t")});
  EXPECT_NE(tiles.exit_code, 0);
  EXPECT_NE(tiles.err.find("camera"), std::string::npos) << tiles.err;
}

TEST(CameraCloudShuffled, AnOrganizedCloudNoCameraFitsIsRefusedByMeshWithTheReason) {
  TempDir dir;
  WriteCameraPcd(dir.Sub("s.pcd"), true);
  ASSERT_EQ(Cli({"ingest", dir.Sub("a"), dir.Sub("s.pcd"), "--progress", "none"}).exit_code, 0);
  EXPECT_FALSE(OnlyScan(dir.Sub("a")).camera.has_value());
  const auto mesh = Cli({"mesh", dir.Sub("a"), "--progress", "none"});
  EXPECT_NE(mesh.exit_code, 0);
  EXPECT_NE(mesh.err.find("directions of its cells are not known"), std::string::npos) << mesh.err;
}

TEST(CameraCloudReal, TheMugPcdIsMeshedImagedAndPickedInItsOwnLattice) {
  const std::string mug =
      std::string(ASBUILT_SHARED_DATA_DIR) + "/real/pcd/table_scene_mug_stereo_textured.pcd";
  if (!std::ifstream(mug)) GTEST_SKIP() << mug << " is not here";
  TempDir dir;
  ASSERT_EQ(Cli({"ingest", dir.Sub("a"), mug, "--progress", "none"}).exit_code, 0);
  const ScanInfo scan = OnlyScan(dir.Sub("a"));
  ASSERT_TRUE(scan.camera.has_value());
  EXPECT_LT(scan.camera->rms, PinholeEstimate::kMaxRmsPixels);
  ASSERT_EQ(Cli({"mesh", dir.Sub("a"), "--progress", "none"}).exit_code, 0);
  ASSERT_EQ(Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("m.ply")}).exit_code, 0);
  std::ifstream ply(dir.Sub("m.ply"), std::ios::binary);
  long faces = -1;
  for (std::string line; std::getline(ply, line) && line != "end_header";)
    if (line.rfind("element face ", 0) == 0) faces = std::stol(line.substr(13));
  EXPECT_GT(faces, 300000);  // of 209,280 points in a 640 x 480 picture
  ASSERT_EQ(Cli({"image", dir.Sub("a"), "--scan", "0", "--kind", "colour", "-o", dir.Sub("c.png")})
                .exit_code,
            0);
  EXPECT_EQ(ReadPng(dir.Sub("c.png")).width, 640u);
  const auto pick = Cli(
      {"pick", dir.Sub("a"), "--scan", "0", "--pixel", "320,240", "--size", "640x480", "--json"});
  ASSERT_EQ(pick.exit_code, 0) << pick.err;
  EXPECT_FALSE(nlohmann::json::parse(pick.out)["cell"].is_null());
}

}  // namespace
}  // namespace asbuilt
