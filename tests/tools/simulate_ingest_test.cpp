// The simulator's PTX through ingest and back out: every point survives within the quantum, in
// the same lattice order, and the no-return count matches the truth.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/run_command.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::RunCommand;
using testing::TempDir;

struct Point {
  double x, y, z, intensity;
};

// Points with a return from a single-scan PTX file, in file order.
std::vector<Point> ReadPtxPoints(const std::string& path, std::uint64_t& cells) {
  std::ifstream in(path);
  std::string line;
  std::uint64_t columns = 0, rows = 0;
  in >> columns >> rows;
  std::getline(in, line);
  for (int i = 0; i < 8; ++i)
    std::getline(in, line);
  cells = columns * rows;
  std::vector<Point> points;
  for (std::uint64_t i = 0; i < cells && std::getline(in, line); ++i) {
    std::istringstream fields(line);
    Point p{};
    fields >> p.x >> p.y >> p.z >> p.intensity;
    if (p.x != 0 || p.y != 0 || p.z != 0) points.push_back(p);
  }
  return points;
}

TEST(SimulateIngest, SimulatedPtxRoundTripsThroughTheArchive) {
  TempDir dir;
  const std::string cli = ASBUILT_CLI;
  const auto simulated =
      RunCommand({cli, "simulate", "--scene", "targets", "--stations", "1", "--grid", "360x150",
                  "--seed", "11", "-o", dir.Sub("t.ptx"), "--truth", dir.Sub("truth.json")});
  ASSERT_EQ(simulated.exit_code, 0) << simulated.err;
  const auto ingested = RunCommand({cli, "ingest", dir.Sub("a"), dir.Sub("t.ptx"), "--tile", "32"});
  ASSERT_EQ(ingested.exit_code, 0) << ingested.err;
  const auto exported = RunCommand(
      {cli, "export-points", dir.Sub("a"), "--scan", "t-0", "-o", "-", "--format", "xyz"});
  ASSERT_EQ(exported.exit_code, 0) << exported.err;

  std::uint64_t cells = 0;
  const auto source = ReadPtxPoints(dir.Sub("t.ptx"), cells);
  ASSERT_GT(source.size(), 1000u);
  std::istringstream out(exported.out);
  std::size_t i = 0;
  Point p{};
  while (out >> p.x >> p.y >> p.z >> p.intensity) {
    ASSERT_LT(i, source.size());
    // PTX text has 5 decimals; the archive rounds to the 0.1 mm quantum.
    EXPECT_NEAR(p.x, source[i].x, 0.5e-4 + 1e-9) << "point " << i;
    EXPECT_NEAR(p.y, source[i].y, 0.5e-4 + 1e-9) << "point " << i;
    EXPECT_NEAR(p.z, source[i].z, 0.5e-4 + 1e-9) << "point " << i;
    EXPECT_NEAR(p.intensity, source[i].intensity, 1e-5) << "point " << i;
    ++i;
  }
  EXPECT_EQ(i, source.size());

  const auto info = RunCommand({cli, "info", dir.Sub("a"), "--json"});
  ASSERT_EQ(info.exit_code, 0);
  const auto json = nlohmann::json::parse(info.out);
  EXPECT_EQ(json["scans"][0]["points"], source.size());
  EXPECT_EQ(json["scans"][0]["no_return"], cells - source.size());
  EXPECT_EQ(json["scans"][0]["columns"], 360);
  EXPECT_EQ(json["scans"][0]["rows"], 150);
}

}  // namespace
}  // namespace asbuilt
