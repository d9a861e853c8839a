// `asbuilt mesh` and `asbuilt export-mesh` as a user runs them, on a simulated pipe rack.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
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

std::string Header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string text, line;
  while (std::getline(in, line) && line != "end_header")
    text += line + "\n";
  return text;
}

TEST(MeshCli, MeshThenExportWholeScanRegionAndBox) {
  TempDir dir;
  ASSERT_EQ(SimulateScan(dir, {.scene = "pipe-rack", .grid = "512x256", .ingest = {"--tile", "32"}})
                .exit_code,
            0);
  // Before the layer exists, export says what to run.
  const auto early = Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("m.ply")});
  EXPECT_EQ(early.exit_code, 2);
  EXPECT_NE(early.err.find("asbuilt mesh"), std::string::npos) << early.err;

  const auto meshed = Cli({"mesh", dir.Sub("a"), "--progress", "none"});
  ASSERT_EQ(meshed.exit_code, 0) << meshed.err;
  EXPECT_NE(meshed.out.find("layer mesh"), std::string::npos) << meshed.out;
  const auto again = Cli({"mesh", dir.Sub("a"), "--progress", "none"});
  ASSERT_EQ(again.exit_code, 0);
  EXPECT_NE(again.out.find("128 done before"), std::string::npos) << again.out;  // 16 × 8 tiles

  const auto whole = Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("m.ply")});
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  unsigned long long vertices = 0, triangles = 0;
  ASSERT_EQ(
      std::sscanf(whole.out.c_str(), "%*s %llu vertices, %llu triangles", &vertices, &triangles), 2)
      << whole.out;
  EXPECT_GT(triangles, 150000u);  // about two per cell of 512 × 256
  const std::string header = Header(dir.Sub("m.ply"));
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("element vertex " + std::to_string(vertices) + "\n"), std::string::npos);
  EXPECT_NE(header.find("element face " + std::to_string(triangles) + "\n"), std::string::npos);

  const auto region = Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "--rect", "0,0,64,32",
                           "--frame", "world", "-o", dir.Sub("r.obj")});
  ASSERT_EQ(region.exit_code, 0) << region.err;
  unsigned long long region_vertices = 0;
  ASSERT_EQ(std::sscanf(region.out.c_str(), "%*s %llu vertices", &region_vertices), 1);
  EXPECT_LE(region_vertices, 64u * 32u);
  EXPECT_GT(region_vertices, 0u);

  const auto off =
      Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "--bbox", "-100,-100,-1,100,100,0.5",
           "--frame", "world", "-o", "-", "--format", "off"});
  ASSERT_EQ(off.exit_code, 0) << off.err;
  std::istringstream text(off.out);
  std::string magic;
  std::getline(text, magic);
  EXPECT_EQ(magic, "OFF");

  EXPECT_EQ(Cli({"verify", dir.Sub("a")}).exit_code, 0);
  const auto info = Cli({"info", dir.Sub("a")});
  EXPECT_NE(info.out.find("layer mesh"), std::string::npos) << info.out;
}

// A binned cloud keeps every point of a cell, so a tile can hold more points (mesh vertices)
// than cells: export-mesh once wrote past its per-tile vertex bits there (room_scan1.pcd).
TEST(MeshCli, ExportsABinnedCloudWithSeveralPointsPerCell) {
  TempDir dir;
  {
    std::ofstream xyz(dir.Sub("wall.xyz"));
    // A wall 5 m in front of the origin, 1 cm apart: ~40 points per 1° cell.
    for (int i = 0; i <= 200; ++i)
      for (int k = 0; k <= 100; ++k)
        xyz << 5.0 << " " << -1.0 + 0.01 * i << " " << -0.5 + 0.01 * k << "\n";
  }
  ASSERT_EQ(Cli({"ingest", dir.Sub("a"), dir.Sub("wall.xyz"), "--origin", "0,0,0", "--resolution",
                 "1", "--progress", "none"})
                .exit_code,
            0);
  ASSERT_EQ(Cli({"mesh", dir.Sub("a"), "--progress", "none"}).exit_code, 0);
  const auto exported = Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("m.ply")});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  unsigned long long vertices = 0, triangles = 0;
  ASSERT_EQ(
      std::sscanf(exported.out.c_str(), "%*s %llu vertices, %llu triangles", &vertices, &triangles),
      2)
      << exported.out;
  EXPECT_GT(triangles, 0u);
  EXPECT_LE(vertices, 201u * 101u);
  EXPECT_NE(Header(dir.Sub("m.ply")).find("element vertex " + std::to_string(vertices) + "\n"),
            std::string::npos);
}

TEST(MeshCli, BadOptionsAreUsageErrors) {
  TempDir dir;
  ASSERT_EQ(SimulateScan(dir, {.scene = "targets", .grid = "256x128"}).exit_code, 0);
  EXPECT_EQ(Cli({"mesh", dir.Sub("a"), "--max-incidence", "120"}).exit_code, 1);
  ASSERT_EQ(Cli({"mesh", dir.Sub("a"), "-q"}).exit_code, 0);
  const auto bad_rect = Cli(
      {"export-mesh", dir.Sub("a"), "--scan", "0", "--rect", "10,10,5,20", "-o", dir.Sub("m.ply")});
  EXPECT_EQ(bad_rect.exit_code, 1);
  EXPECT_NE(bad_rect.err.find("--rect"), std::string::npos) << bad_rect.err;
  EXPECT_EQ(
      Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "--bbox", "1,2,3", "-o", dir.Sub("m.ply")})
          .exit_code,
      1);
  EXPECT_EQ(Cli({"export-mesh", dir.Sub("a"), "--scan", "0", "-o", dir.Sub("m.dxf")}).exit_code, 1);
  EXPECT_EQ(Cli({"export-mesh", dir.Sub("a"), "--scan", "9", "-o", dir.Sub("m.ply")}).exit_code, 2);
  EXPECT_FALSE(std::ifstream(dir.Sub("m.ply")).good()) << "a failed export leaves no file";
}

}  // namespace
}  // namespace asbuilt
