// The binning grid follows the scanner (index/angular_spacing.hpp): a simulated single-station
// scan written as an unstructured XYZ cloud in world coordinates and ingested with --origin at
// its station keeps almost every point as a lattice point, on a grid of the scanner's own steps;
// a merged two-station cloud with no origin keeps every point on a bounded grid.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>

#include "engine/ingest/ingest.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;
constexpr double kPi = std::numbers::pi;
constexpr double kDegree = kPi / 180;

// A room (an axis-aligned box in the world) scanned from `station`: columns × rows beams over the
// full turn and zenith 15°..145°, the scanner's azimuth phase off the turn's start, a window
// without returns, 3 % dark cells, range noise σ 2 mm and 2 % mixed pixels (a return part-way
// along the beam), coordinates written to 0.1 mm like a LAS.
struct Station {
  std::array<double, 3> position;
  std::uint32_t columns, rows;
  double azimuth_step() const { return 2 * kPi / columns; }
  double zenith_step() const { return 130 * kDegree / rows; }
};

std::uint64_t ScanRoom(const Station& s, unsigned seed, std::ofstream& out) {
  const std::array<double, 3> low = {95.0, -47.0, 10.4}, high = {118.0, -30.0, 15.2};
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, 0.002);
  std::uniform_real_distribution<double> unit(0, 1);
  std::uint64_t written = 0;
  char line[128];
  for (std::uint32_t c = 0; c < s.columns; ++c)
    for (std::uint32_t r = 0; r < s.rows; ++r) {
      const double azimuth = -kPi + (c + 0.123) * s.azimuth_step();
      const double zenith = 15 * kDegree + (r + 0.5) * s.zenith_step();
      if (azimuth > 0.5 && azimuth < 0.9 && zenith > 1.0 && zenith < 1.4) continue;  // window
      if (unit(rng) < 0.03) continue;
      const double d[3] = {std::cos(azimuth) * std::sin(zenith),
                           std::sin(azimuth) * std::sin(zenith), std::cos(zenith)};
      double range = 1e30;
      for (int k = 0; k < 3; ++k) {
        const double wall =
            d[k] > 0 ? high[static_cast<std::size_t>(k)] : low[static_cast<std::size_t>(k)];
        if (d[k] != 0)
          range = std::min(range, (wall - s.position[static_cast<std::size_t>(k)]) / d[k]);
      }
      range += noise(rng);
      if (unit(rng) < 0.02) range *= 0.4 + 0.5 * unit(rng);
      std::snprintf(line, sizeof line, "%.4f %.4f %.4f\n", s.position[0] + range * d[0],
                    s.position[1] + range * d[1], s.position[2] + range * d[2]);
      out << line;
      ++written;
    }
  return written;
}

IngestOptions Options(const std::string& archive, const std::string& file) {
  IngestOptions options;
  options.archive = archive;
  options.files = {file};
  options.tile_size = 64;
  options.progress = ProgressMode::kNone;
  options.memory_bytes = 256u << 20;
  return options;
}

ScanInfo OnlyScan(const std::string& archive) {
  auto store = std::move(OpenArchive(archive, {.read_only = true}).value());
  auto snapshot = std::move(store->Snapshot().value());
  auto scans = std::move(ReadScans(snapshot).value());
  EXPECT_EQ(scans.size(), 1u);
  return scans.at(0);
}

TEST(BinnedSpacing, ASingleStationCloudAroundItsStationKeepsItsLatticeOnTheScannersSteps) {
  TempDir dir;
  const Station station{{104.25, -40.5, 12.0}, 1200, 500};  // 0.3° x 0.26°
  std::uint64_t written = 0;
  {
    std::ofstream out(dir.Sub("one.xyz"));
    written = ScanRoom(station, 1, out);
  }
  IngestOptions options = Options(dir.Sub("a"), dir.Sub("one.xyz"));
  options.origin = station.position;
  auto report = Ingest(options, nullptr);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  const ScanInfo scan = OnlyScan(dir.Sub("a"));
  EXPECT_EQ(scan.stats.records, written);
  EXPECT_EQ(scan.stats.points, written);
  // At most 5 % stacked behind a lattice point: in fact only a handful.
  EXPECT_LE(static_cast<double>(scan.stats.stacked), 0.05 * static_cast<double>(written));
  EXPECT_LE(static_cast<double>(scan.stats.stacked), 0.005 * static_cast<double>(written));
  EXPECT_EQ(scan.columns, station.columns);
  EXPECT_NEAR(scan.azimuth_step, station.azimuth_step(), 0.01 * station.azimuth_step());
  EXPECT_NEAR(scan.zenith_step, station.zenith_step(), 0.01 * station.zenith_step());
  EXPECT_NEAR(static_cast<double>(scan.rows), station.rows, 2);

  // The old density rule's grid for the same points stacked a large share; a given
  // resolution still overrides the measured steps.
  IngestOptions given = Options(dir.Sub("b"), dir.Sub("one.xyz"));
  given.origin = station.position;
  given.resolution_degrees = 0.5;
  ASSERT_TRUE(Ingest(given, nullptr).ok());
  const ScanInfo coarse = OnlyScan(dir.Sub("b"));
  EXPECT_NEAR(coarse.azimuth_step, 0.5 * kDegree, 1e-3 * kDegree);
  EXPECT_NEAR(coarse.zenith_step, 0.5 * kDegree, 1e-9);
  EXPECT_EQ(coarse.stats.points, written);
  EXPECT_GT(coarse.stats.stacked, written / 2);
}

TEST(BinnedSpacing, AMergedTwoStationCloudWithoutAnOriginKeepsEveryPointOnABoundedGrid) {
  TempDir dir;
  std::uint64_t written = 0;
  {
    std::ofstream out(dir.Sub("two.xyz"));
    written = ScanRoom({{104.25, -40.5, 12.0}, 900, 400}, 2, out);
    written += ScanRoom({{110.0, -35.25, 11.5}, 1000, 450}, 3, out);
  }
  for (const std::uint64_t memory : {std::uint64_t{256} << 20, std::uint64_t{24} << 20}) {
    const std::string archive = dir.Sub("m" + std::to_string(memory));
    IngestOptions options = Options(archive, dir.Sub("two.xyz"));
    options.memory_bytes = memory;  // the second spills the grid
    auto report = Ingest(options, nullptr);
    ASSERT_TRUE(report.ok()) << report.status().ToString();
    const ScanInfo scan = OnlyScan(archive);
    EXPECT_EQ(scan.stats.records, written);
    EXPECT_EQ(scan.stats.points, written);
    const double cells = double{1} * scan.columns * scan.rows;
    EXPECT_LE(cells, 4.2 * static_cast<double>(written));
    EXPECT_GE(cells, 0.25 * static_cast<double>(written));
    EXPECT_EQ(scan.stats.points - scan.stats.stacked + scan.stats.no_return, cells);
  }
}

}  // namespace
}  // namespace asbuilt
