// MeasureSpacing and the grids FitAngularGrid fits with it: a scanner's lattice of unequal steps
// is found with its phase (so each sample gets a cell of its own) through jitter and dropouts,
// a cloud without a lattice falls back to the density rule within a bounded number of cells,
// and the sample does not depend on the order or split of the points.
#include "index/angular_spacing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <set>

#include "index/angular_grid.hpp"

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDegree = kPi / 180;

struct Lattice {
  std::uint32_t columns = 1200, rows = 500;
  double azimuth_start = -kPi, azimuth_span = 2 * kPi;  // columns at start + (c + phase)·Δθ
  double zenith_start = 0.3, zenith_span = 100 * kDegree;
  double phase = 0.37;   // of a step, both axes
  double jitter = 0.02;  // of a step, uniform ±
  double dropout = 0.2;  // cells without a return
  double azimuth_step() const { return azimuth_span / columns; }
  double zenith_step() const { return zenith_span / rows; }
};

// The lattice's directions in an order given by `seed` (the cells in a shuffled order).
std::vector<std::array<double, 2>> Directions(const Lattice& l, unsigned seed) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0, 1), jitter(-l.jitter, l.jitter);
  std::vector<std::array<double, 2>> out;
  for (std::uint32_t c = 0; c < l.columns; ++c)
    for (std::uint32_t r = 0; r < l.rows; ++r) {
      if (unit(rng) < l.dropout) continue;
      double a = l.azimuth_start + (c + l.phase + jitter(rng)) * l.azimuth_step();
      if (a > kPi) a -= 2 * kPi;
      const double z = l.zenith_start + (r + l.phase + jitter(rng)) * l.zenith_step();
      out.push_back({a, z});
    }
  std::shuffle(out.begin(), out.end(), std::mt19937(seed));
  return out;
}

AngularExtent ExtentOf(const std::vector<std::array<double, 2>>& directions) {
  AngularExtent extent;
  for (const auto& [a, z] : directions)
    extent.Add(AngularExtent::BinOf(a, z), a, z);
  return extent;
}

// How many directions share a cell with an earlier one.
std::size_t Stacked(const AngularGrid& grid, const std::vector<std::array<double, 2>>& directions) {
  std::set<std::pair<std::uint32_t, std::uint32_t>> cells;
  std::size_t stacked = 0;
  for (const auto& [a, z] : directions) {
    const auto cell = grid.CellOf(a, z);
    EXPECT_TRUE(cell.has_value());
    if (cell && !cells.insert({cell->column, cell->row}).second) ++stacked;
  }
  return stacked;
}

TEST(MeasureSpacing, FindsUnequalStepsAndThePhaseThroughJitterAndDropouts) {
  const Lattice l;  // 0.3° x 0.2°
  const auto directions = Directions(l, 1);
  const AngularExtent extent = ExtentOf(directions);
  const auto measured = MeasureSpacing(extent.spacing(), 0.25 * kDegree);
  ASSERT_TRUE(measured.has_value());
  EXPECT_NEAR(measured->azimuth.step, l.azimuth_step(), 1e-4 * l.azimuth_step());
  EXPECT_NEAR(measured->zenith.step, l.zenith_step(), 1e-4 * l.zenith_step());
  EXPECT_GT(measured->zenith.coherence, 0.9);
  // The zenith samples lie at zenith_start + (r + phase)·Δφ.
  const double expected = std::fmod(l.zenith_start + l.phase * l.zenith_step(), l.zenith_step());
  EXPECT_NEAR(measured->zenith.phase, expected, 0.01 * l.zenith_step());

  auto grid = FitAngularGrid(extent, 0, 64);
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  EXPECT_TRUE(grid->wraps());
  EXPECT_EQ(grid->columns(), l.columns);
  EXPECT_EQ(grid->rows(), l.rows);
  EXPECT_NEAR(grid->zenith_step(), l.zenith_step(), 1e-4 * l.zenith_step());
  EXPECT_EQ(Stacked(*grid, directions), 0u);  // one sample per cell: the cells are centred
}

TEST(MeasureSpacing, AnArcOfAFineScannerGetsItsOwnStepsAndPhase) {
  Lattice l;
  l.columns = 1500;  // 0.04° over 60°, 0.06° in zenith: finer than the 0.2° bins of the extent
  l.rows = 500;
  l.azimuth_start = 150 * kDegree;  // across the seam
  l.azimuth_span = 60 * kDegree;
  l.zenith_span = 30 * kDegree;
  l.phase = 0.81;
  const auto directions = Directions(l, 2);
  auto grid = FitAngularGrid(ExtentOf(directions), 0, 64);
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  EXPECT_FALSE(grid->wraps());
  EXPECT_NEAR(grid->azimuth_step(), l.azimuth_step(), 1e-4 * l.azimuth_step());
  EXPECT_NEAR(grid->zenith_step(), l.zenith_step(), 1e-4 * l.zenith_step());
  EXPECT_LE(grid->columns(), l.columns + 1);
  EXPECT_LE(grid->rows(), l.rows + 1);
  EXPECT_EQ(Stacked(*grid, directions), 0u);
}

TEST(MeasureSpacing, RandomDirectionsHaveNoLatticeAndGetABoundedGrid) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> a(-kPi, kPi), u(-1, 1);
  std::vector<std::array<double, 2>> directions;
  for (int i = 0; i < 200000; ++i)
    directions.push_back({a(rng), std::acos(u(rng))});
  const AngularExtent extent = ExtentOf(directions);
  EXPECT_FALSE(MeasureSpacing(extent.spacing(), 0.5 * kDegree).has_value());
  auto grid = FitAngularGrid(extent, 0, 64);
  ASSERT_TRUE(grid.ok());
  const double cells = double{1} * grid->columns() * grid->rows();
  EXPECT_LE(cells, 4.2 * static_cast<double>(directions.size()));
  EXPECT_GE(cells, 0.5 * static_cast<double>(directions.size()));
}

// A profile scanner turned about its axis (indoor and mobile rigs, as PCL's room_scan1): each
// sweep samples the zenith at a fixed step, but the sweeps stand at uneven azimuths. Square cells
// of the density's side, finer than the sweeps in azimuth and coarser than the rows in zenith,
// left whole columns empty and stacked points in the others.
TEST(MeasureSpacing, AProfileScannerKeepsItsZenithStepWhenTheAzimuthHasNoLattice) {
  const double zenith_step = 0.972 * kDegree;
  const double gaps[] = {0.78, 0.98, 1.19, 1.21, 1.22, 1.2, 1.23};  // degrees, as room_scan1's
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, 6);
  std::uniform_real_distribution<double> jitter(-0.01, 0.01);
  std::vector<std::array<double, 2>> directions;
  std::vector<double> sweeps;
  for (double a = -kPi; a < kPi - 1.3 * kDegree; a += gaps[pick(rng)] * kDegree)
    sweeps.push_back(a);
  for (const double a : sweeps)
    for (int r = 0; r < 120; ++r)
      directions.push_back({a, 0.5 + (r + 0.3 + jitter(rng)) * zenith_step});
  const AngularExtent extent = ExtentOf(directions);
  const AxisMeasurements axes = MeasureEachAxis(extent.spacing(), 1.06 * kDegree);
  EXPECT_FALSE(axes.azimuth.has_value());
  ASSERT_TRUE(axes.zenith.has_value());
  EXPECT_FALSE(MeasureSpacing(extent.spacing(), 1.06 * kDegree).has_value());

  auto grid = FitAngularGrid(extent, 0, 64);
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  EXPECT_NEAR(grid->zenith_step(), zenith_step, 1e-3 * zenith_step);
  EXPECT_LE(grid->rows(), 121u);
  // About one column per sweep, so few columns are empty (the uneven gaps leave some).
  std::set<std::uint32_t> filled;
  for (const auto& [a, z] : directions)
    if (const auto cell = grid->CellOf(a, z)) filled.insert(cell->column);
  const double empty = 1.0 - static_cast<double>(filled.size()) / grid->columns();
  EXPECT_LT(empty, 0.08) << grid->columns() << " columns for " << sweeps.size() << " sweeps";
  EXPECT_LT(Stacked(*grid, directions), directions.size() / 10);
}

TEST(MeasureSpacing, TheSampleIsTheSameInAnyOrderAndSplitAndStaysWithinItsCap) {
  Lattice l;
  l.columns = 2400;  // 960 000 cells, 768 000 samples: past the cap of each axis
  l.rows = 400;
  const auto directions = Directions(l, 3);
  const AngularExtent whole = ExtentOf(directions);
  ASSERT_LE(whole.spacing().row_entries().size(), SpacingSample::kCap);
  ASSERT_GT(whole.spacing().row_entries().size(), SpacingSample::kCap / 4);
  // In three parts of another order, merged in another order.
  const auto shuffled = Directions(l, 4);
  AngularExtent parts[3];
  for (std::size_t i = 0; i < shuffled.size(); ++i) {
    const auto& [a, z] = shuffled[i];
    parts[i % 3].Add(AngularExtent::BinOf(a, z), a, z);
  }
  parts[2].Merge(parts[0]);
  parts[2].Merge(parts[1]);
  auto sorted = [](std::vector<SpacingSample::Entry> e) {
    std::vector<std::pair<std::uint32_t, double>> out;
    for (const auto& x : e)
      out.push_back({x.strip, x.angle});
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(sorted(parts[2].spacing().row_entries()), sorted(whole.spacing().row_entries()));
  EXPECT_EQ(sorted(parts[2].spacing().column_entries()), sorted(whole.spacing().column_entries()));
  auto a = FitAngularGrid(whole, 0, 64), b = FitAngularGrid(parts[2], 0, 64);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->columns(), l.columns);
  EXPECT_EQ(a->rows(), b->rows());
  EXPECT_EQ(a->azimuth_start(), b->azimuth_start());
  EXPECT_EQ(a->zenith_start(), b->zenith_start());
  EXPECT_EQ(a->zenith_step(), b->zenith_step());
}

TEST(MeasureSpacing, EntriesWithLargeJitterAreLeftOut) {
  // Points next to the pole: their azimuth jitter would fill the gaps between the columns.
  Lattice l;
  l.columns = 720;
  l.rows = 300;
  const auto directions = Directions(l, 6);
  AngularExtent extent;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> any(-kPi, kPi);
  for (const auto& [a, z] : directions) {
    const std::uint32_t bin = AngularExtent::BinOf(a, z);
    extent.Count(bin);
    extent.Extend(bin % AngularExtent::kAzimuthBins, a, z);
    const bool noisy = rng() % 4 == 0;  // a quarter at random azimuths, with their large jitter
    if (extent.spacing().WantsRow(bin))
      extent.spacing().AddToRow(bin, noisy ? any(rng) : a, noisy ? 0.1 : 1e-6);
    if (extent.spacing().WantsColumn(bin)) extent.spacing().AddToColumn(bin, z, 1e-6);
  }
  const auto measured = MeasureSpacing(extent.spacing(), 0.5 * kDegree);
  ASSERT_TRUE(measured.has_value());
  EXPECT_NEAR(measured->azimuth.step, l.azimuth_step(), 1e-4 * l.azimuth_step());
}

}  // namespace
}  // namespace asbuilt
