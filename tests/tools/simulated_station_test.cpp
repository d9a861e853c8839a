// The simulator's station as an unstructured cloud (issue 18, item 2): a pipe-rack station of
// unequal steps ingested, exported as binary PLY in the world frame (no lattice), and ingested
// again with --origin at the station keeps almost every point as a lattice point on the
// scanner's own grid; without an origin every point is kept on a bounded grid.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::RunCommand;
using testing::TempDir;

nlohmann::json Scan(const std::string& archive) {
  const auto info = RunCommand({ASBUILT_CLI, "info", archive, "--json"});
  EXPECT_EQ(info.exit_code, 0) << info.err;
  return nlohmann::json::parse(info.out)["scans"][0];
}

TEST(SimulatedStation, AsAWorldFramePlyAroundItsStationItKeepsTheScannersLattice) {
  TempDir dir;
  const std::string cli = ASBUILT_CLI;
  // 1200 x 600 over 360° x 150°: 0.3° x 0.25°.
  auto run = RunCommand({cli, "simulate", "--scene", "pipe-rack", "--stations", "1", "--grid",
                         "1200x600", "--seed", "5", "-o", dir.Sub("s.ptx")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  run = RunCommand({cli, "ingest", dir.Sub("lattice"), dir.Sub("s.ptx")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto lattice = Scan(dir.Sub("lattice"));
  run = RunCommand({cli, "export-points", dir.Sub("lattice"), "--scan", "0", "--frame", "world",
                    "-o", dir.Sub("w.ply")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto& pose = lattice["pose"];
  const std::string origin = std::to_string(pose[3].get<double>()) + "," +
                             std::to_string(pose[7].get<double>()) + "," +
                             std::to_string(pose[11].get<double>());
  run = RunCommand({cli, "ingest", dir.Sub("binned"), dir.Sub("w.ply"), "--origin", origin});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto binned = Scan(dir.Sub("binned"));
  const auto points = lattice["points"].get<std::uint64_t>();
  EXPECT_EQ(binned["records"].get<std::uint64_t>(), points);
  EXPECT_EQ(binned["points"].get<std::uint64_t>(), points);
  EXPECT_FALSE(binned["structured"].get<bool>());
  EXPECT_LE(binned["stacked"].get<double>(), 0.05 * static_cast<double>(points));
  EXPECT_EQ(binned["columns"].get<std::uint32_t>(), 1200u);
  EXPECT_NEAR(binned["rows"].get<double>(), 600, 2);

  // Around the box centre, which is no scanner: every point, a bounded grid.
  run = RunCommand({cli, "ingest", dir.Sub("centre"), dir.Sub("w.ply")});
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto centre = Scan(dir.Sub("centre"));
  EXPECT_EQ(centre["points"].get<std::uint64_t>(), points);
  const double cells = centre["columns"].get<double>() * centre["rows"].get<double>();
  EXPECT_LE(cells, 4.2 * static_cast<double>(points));
}

}  // namespace
}  // namespace asbuilt
