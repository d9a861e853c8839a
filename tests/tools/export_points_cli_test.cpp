// `asbuilt export-points` to LAS and E57 as a user runs it: a simulated station written as both
// (read back by the test kit's independent readers), and names it cannot write refused.
#include <gtest/gtest.h>

#include <cmath>

#include "tests/support/e57_test_reader.hpp"
#include "tests/support/las_test_reader.hpp"
#include "tests/tools/cli_runner.hpp"

namespace asbuilt {
namespace {

using testing::Cli;
using testing::SimulateScan;
using testing::TempDir;

TEST(ExportPointsCli, WritesLasInTheWorldFrameAndE57WithThePoseAndLattice) {
  TempDir dir;
  ASSERT_EQ(SimulateScan(dir, {.scene = "pipe-rack", .grid = "256x128"}).exit_code, 0);
  const auto ply = Cli({"export-points", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("p.xyz")});
  ASSERT_EQ(ply.exit_code, 0) << ply.err;
  const auto las = Cli(
      {"export-points", dir.Sub("a"), "--scan", "0", "--frame", "world", "-o", dir.Sub("p.las")});
  ASSERT_EQ(las.exit_code, 0) << las.err;
  const auto e57 = Cli({"export-points", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("p.e57")});
  ASSERT_EQ(e57.exit_code, 0) << e57.err;
  testing::LasTestFile l;
  ASSERT_NO_THROW(l = testing::ReadLasForTest(dir.Sub("p.las")));
  testing::E57TestFile e;
  ASSERT_NO_THROW(e = testing::ReadE57ForTest(dir.Sub("p.e57")));
  ASSERT_EQ(e.scans.size(), 1u);
  EXPECT_GT(l.count, 10000u);
  EXPECT_EQ(e.scans[0].record_count, l.count);
  ASSERT_TRUE(e.scans[0].index_bounds.has_value());
  EXPECT_EQ((*e.scans[0].index_bounds)[1], 127) << "rows 0..127 of the 256 x 128 grid";
  EXPECT_EQ((*e.scans[0].index_bounds)[3], 255);
  // The LAS point in the world frame is the E57 point moved by the pose (w x y z, t).
  const auto& s = e.scans[0];
  const double w = s.rotation[0], x = s.rotation[1], y = s.rotation[2], z = s.rotation[3];
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)},
                          {2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)},
                          {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)}};
  for (std::size_t i = 0; i < l.points.size(); i += 97) {
    const double p[3] = {s.values.at("cartesianX")[i], s.values.at("cartesianY")[i],
                         s.values.at("cartesianZ")[i]};
    const double world[3] = {l.points[i].x, l.points[i].y, l.points[i].z};
    for (int k = 0; k < 3; ++k)
      ASSERT_NEAR(r[k][0] * p[0] + r[k][1] * p[1] + r[k][2] * p[2] +
                      s.translation[static_cast<std::size_t>(k)],
                  world[k], 2e-4);
  }
}

TEST(ExportPointsCli, UnknownNamesAndStandardOutputForLasOrE57AreUsageErrors) {
  TempDir dir;
  ASSERT_EQ(SimulateScan(dir, {.scene = "targets", .grid = "64x32"}).exit_code, 0);
  const auto laz = Cli({"export-points", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("p.laz")});
  EXPECT_EQ(laz.exit_code, 1);
  EXPECT_NE(laz.err.find("is not ply, xyz, pcd, las or e57"), std::string::npos) << laz.err;
  const auto piped =
      Cli({"export-points", dir.Sub("a"), "--scan", "0", "-o", "-", "--format", "las"});
  EXPECT_EQ(piped.exit_code, 1);
  EXPECT_NE(piped.err.find("need a regular file"), std::string::npos) << piped.err;
  const auto world = Cli(
      {"export-points", dir.Sub("a"), "--scan", "0", "--frame", "world", "-o", dir.Sub("p.e57")});
  EXPECT_EQ(world.exit_code, 1);
  EXPECT_NE(world.err.find("scanner-frame points with the scan's pose"), std::string::npos)
      << world.err;
}

}  // namespace
}  // namespace asbuilt
