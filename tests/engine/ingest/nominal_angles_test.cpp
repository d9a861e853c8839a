// NominalAngles: the azimuth and zenith steps of a lattice from its points are the same whether
// the points come column by column (PTX), in any order folded at the end (an indexed E57 whole
// grid), or folded band by band, and a scan resumed from a folded estimate ends with the same one.
#include "engine/ingest/pipeline/nominal_angles.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace asbuilt {
namespace {

struct Sample {
  std::uint32_t column, row;
  std::int64_t q[3];
};

// A lattice of `columns` x `rows` directions, azimuth from 0.3 rad down by 2 mrad a column,
// zenith from 0.5 rad up by 3 mrad a row, 20 m away, in quanta of 0.1 mm.
std::vector<Sample> Lattice(std::uint32_t columns, std::uint32_t rows) {
  std::vector<Sample> samples;
  for (std::uint32_t c = 0; c < columns; ++c)
    for (std::uint32_t r = 0; r < rows; ++r) {
      const double azimuth = 0.3 - 0.002 * c, zenith = 0.5 + 0.003 * r;
      Sample s{c, r, {}};
      s.q[0] = std::llround(2e5 * std::sin(zenith) * std::cos(azimuth));
      s.q[1] = std::llround(2e5 * std::sin(zenith) * std::sin(azimuth));
      s.q[2] = std::llround(2e5 * std::cos(zenith));
      samples.push_back(s);
    }
  return samples;
}

// Every sample in the order given, folded at the end.
NominalAngles Estimate(const std::vector<Sample>& samples, std::uint32_t columns) {
  NominalAngles angles;
  for (const Sample& s : samples)
    angles.Add(s.column, s.row, s.q);
  angles.Fold(columns);
  return angles;
}

ScanInfo Finished(const NominalAngles& angles, std::uint32_t columns, std::uint32_t rows) {
  ScanInfo scan;
  scan.columns = columns;
  scan.rows = rows;
  angles.Finish(scan);
  return scan;
}

TEST(NominalAngles, EstimatesTheLatticeStepsInColumnOrder) {
  const ScanInfo scan = Finished(Estimate(Lattice(40, 33), 40), 40, 33);
  EXPECT_NEAR(scan.azimuth_step, -0.002, 1e-6);
  EXPECT_NEAR(scan.azimuth_start, 0.3, 1e-5);
  EXPECT_NEAR(scan.zenith_step, 0.003, 1e-6);
  EXPECT_NEAR(scan.zenith_start, 0.5, 1e-5);
  EXPECT_FALSE(scan.azimuth_wraps);
}

TEST(NominalAngles, AnyArrivalOfTheColumnsFoldsToTheSameAzimuthAndAResumeEndsTheSame) {
  const auto samples = Lattice(40, 33);
  const NominalAngles in_order = Estimate(samples, 40);

  // Columns shuffled within each band of 8, folded band by band: the azimuth sweep is the same
  // (zenith sums follow the arrival order, so they are compared within rounding).
  std::mt19937 rng(3);
  NominalAngles by_bands;
  for (std::uint32_t band = 0; band < 40; band += 8) {
    std::vector<Sample> part;
    for (const Sample& s : samples)
      if (s.column >= band && s.column < band + 8) part.push_back(s);
    std::shuffle(part.begin(), part.end(), rng);
    for (const Sample& s : part)
      by_bands.Add(s.column, s.row, s.q);
    by_bands.Fold(band + 8);
  }
  EXPECT_EQ(by_bands.folded().sweep, in_order.folded().sweep);
  EXPECT_EQ(by_bands.folded().first_azimuth, in_order.folded().first_azimuth);
  EXPECT_EQ(by_bands.folded().last_column, in_order.folded().last_column);
  EXPECT_NEAR(by_bands.folded().sum_row_zenith, in_order.folded().sum_row_zenith, 1e-9);

  // Resumed after column 16 from the folded estimate: the same estimate, bit for bit.
  NominalAngles first_part;
  for (const Sample& s : samples)
    if (s.column < 16) first_part.Add(s.column, s.row, s.q);
  first_part.Fold(16);
  NominalAngles resumed(16, first_part.folded());
  for (const Sample& s : samples)
    if (s.column >= 16) resumed.Add(s.column, s.row, s.q);
  resumed.Fold(40);
  const ScanInfo a = Finished(in_order, 40, 33), b = Finished(resumed, 40, 33);
  EXPECT_EQ(a.azimuth_step, b.azimuth_step);
  EXPECT_EQ(a.azimuth_start, b.azimuth_start);
  EXPECT_EQ(a.zenith_step, b.zenith_step);
  EXPECT_EQ(a.zenith_start, b.zenith_start);
}

TEST(NominalAngles, DisabledEstimatesNothingAndAFullTurnWraps) {
  const auto samples = Lattice(40, 33);
  NominalAngles off(0, {}, false);
  for (const Sample& s : samples)
    off.Add(s.column, s.row, s.q);
  off.Fold(40);
  const ScanInfo none = Finished(off, 40, 33);
  EXPECT_EQ(none.azimuth_step, ScanInfo{}.azimuth_step);
  EXPECT_EQ(none.zenith_step, ScanInfo{}.zenith_step);

  // 100 columns a full turn apart: the grid wraps.
  NominalAngles turn;
  for (std::uint32_t c = 0; c < 100; ++c) {
    const double azimuth = -std::numbers::pi + (c + 0.5) * 2 * std::numbers::pi / 100;
    const std::int64_t q[3] = {std::llround(1e5 * std::cos(azimuth)),
                               std::llround(1e5 * std::sin(azimuth)), 1000};
    turn.Add(c, 0, q);
  }
  turn.Fold(100);
  EXPECT_TRUE(Finished(turn, 100, 1).azimuth_wraps);
}

}  // namespace
}  // namespace asbuilt
