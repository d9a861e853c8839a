// Fast exact binning: the approximate direction stays within its bound, and cells and extents
// come out exactly as index/angular_grid.hpp computes them from DirectionOf.
#include "engine/ingest/pipeline/fast_direction.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;

// Points as the ingest sees them (multiples of a 0.1 mm quantum): random directions over the
// sphere at 0.5..80 m, points on the axes, next to the poles and on the azimuth seam.
std::vector<std::array<double, 3>> Points(int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0), range(0.5, 80.0);
  std::vector<std::array<double, 3>> points;
  auto quantised = [](double v) { return std::round(v / 1e-4) * 1e-4; };
  for (int i = 0; i < count; ++i) {
    double d[3] = {unit(rng), unit(rng), unit(rng)};
    const double n = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    if (n == 0) continue;
    const double r = range(rng);
    points.push_back({quantised(r * d[0] / n), quantised(r * d[1] / n), quantised(r * d[2] / n)});
  }
  for (double r : {1e-4, 0.5, 3.0}) {
    points.push_back({r, 0, 0});
    points.push_back({-r, 0, 0});  // azimuth π: the seam
    points.push_back({0, r, 0});
    points.push_back({0, -r, 0});
    points.push_back({0, 0, r});  // the poles
    points.push_back({0, 0, -r});
    points.push_back({1e-4, 0, r});  // just off them
    points.push_back({-1e-4, -1e-4, -r});
    points.push_back({-r, -1e-4, 0.2});  // just below the seam
  }
  return points;
}

TEST(FastDirection, ApproxDirectionIsWithinItsBoundOfDirectionOf) {
  for (const auto& p : Points(200000, 1)) {
    double azimuth, zenith;
    ASSERT_TRUE(ApproxDirection(p[0], p[1], p[2], azimuth, zenith));
    const Direction exact = DirectionOf(p[0], p[1], p[2]);
    EXPECT_LE(std::abs(azimuth - exact.azimuth), kApproxDirectionError)
        << p[0] << " " << p[1] << " " << p[2];
    EXPECT_LE(std::abs(zenith - exact.zenith), kApproxDirectionError)
        << p[0] << " " << p[1] << " " << p[2];
  }
  double azimuth, zenith;
  EXPECT_FALSE(ApproxDirection(0, 0, 0, azimuth, zenith));
}

TEST(FastCells, CellOfEqualsTheGridsCellOfTheExactDirection) {
  const auto points = Points(100000, 2);
  struct Case {
    double azimuth_start, azimuth_step;
    std::uint32_t columns;
    double zenith_start, zenith_step;
    std::uint32_t rows;
    bool wraps;
  };
  const Case cases[] = {
      {-kPi, 2 * kPi / 3600, 3600, 0, kPi / 1800, 1800, true},  // full sphere, 0.1°
      {-kPi, 2 * kPi / 7, 7, 0, kPi / 3, 3, true},              // very coarse
      {-0.3, 1e-3, 2000, 0.4, 1e-3, 1500, false},               // a window, with outside
      {2.5, 2e-4, 8000, 1.0, 2e-4, 3000, false},                // across the seam
      {-kPi, 2 * kPi / 2000000, 2000000, 0, kPi / 1000000, 1000000, true},  // fine: many defer
  };
  for (const Case& c : cases) {
    auto grid = AngularGrid::Create(c.azimuth_start, c.azimuth_step, c.columns, c.zenith_start,
                                    c.zenith_step, c.rows, c.wraps);
    ASSERT_TRUE(grid.ok()) << grid.status().ToString();
    const FastCells fast(*grid);
    auto check = [&](double x, double y, double z) {
      const Direction d = DirectionOf(x, y, z);
      const auto expected = grid->CellOf(d.azimuth, d.zenith);
      const auto got = fast.CellOf(x, y, z);
      ASSERT_EQ(got.has_value(), expected.has_value()) << x << " " << y << " " << z;
      if (expected) {
        ASSERT_EQ(*got, *expected) << x << " " << y << " " << z;
      }
    };
    for (const auto& p : points)
      check(p[0], p[1], p[2]);
    // Directions right on cell edges (and a hair either side), where the fast path must defer.
    for (std::uint32_t column = 0; column < c.columns; column += std::max(1u, c.columns / 500))
      for (double nudge : {-1e-12, 0.0, 1e-12}) {
        const double azimuth = c.azimuth_start + column * c.azimuth_step + nudge;
        const double zenith = c.zenith_start + (column % c.rows) * c.zenith_step + nudge;
        const double r = 7.3;
        check(r * std::cos(azimuth) * std::sin(zenith), r * std::sin(azimuth) * std::sin(zenith),
              r * std::cos(zenith));
      }
  }
}

TEST(FastCells, FewPointsOfACoarseGridNeedTheExactComputation) {
  auto grid = AngularGrid::Create(-kPi, 2 * kPi / 3600, 3600, 0, kPi / 1800, 1800, true);
  ASSERT_TRUE(grid.ok());
  const FastCells fast(*grid);
  const auto points = Points(100000, 3);
  const std::uint64_t before = FastCells::exact_fallbacks();
  for (const auto& p : points)
    ASSERT_TRUE(fast.CellOf(p[0], p[1], p[2]).has_value());
  // 2e-7 rad either side of edges 1.7e-3 rad apart, on two axes: well under 1 % of the points.
  EXPECT_LT(FastCells::exact_fallbacks() - before, points.size() / 100);
}

TEST(ExtentPart, PartsMergedInAnyOrderFitTheGridOfAddingEveryPointExactly) {
  // A partial scan (azimuth -40°..110°, zenith 30°..120°) in quanta of 0.1 mm, so that many
  // extremes are decided by points near edges of the 0.2° bins and by equal directions.
  std::vector<std::array<std::int64_t, 3>> points;
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> azimuth(-0.7, 1.9), zenith(0.52, 2.09), range(1, 30);
  for (int i = 0; i < 60000; ++i) {
    const double t = azimuth(rng), p = zenith(rng), r = range(rng);
    points.push_back({std::llround(r * std::cos(t) * std::sin(p) / 1e-4),
                      std::llround(r * std::sin(t) * std::sin(p) / 1e-4),
                      std::llround(r * std::cos(p) / 1e-4)});
    if (i % 10 == 0) points.push_back({2 * points.back()[0], 2 * points.back()[1], 0});
  }
  AngularExtent reference;
  for (const auto& q : points) {
    const Direction d = DirectionOf(q[0] * 1e-4, q[1] * 1e-4, q[2] * 1e-4);
    reference.Add(AngularExtent::BinOf(d.azimuth, d.zenith), d.azimuth, d.zenith);
  }
  ExtentPart parts[3];
  for (std::size_t i = 0; i < points.size(); ++i)
    ASSERT_TRUE(parts[(i * 7) % 3].Add(points[i].data(), 1e-4));
  ExtentPart forward, backward;
  for (int k = 0; k < 3; ++k) {
    forward.Merge(parts[k]);
    backward.Merge(parts[2 - k]);
  }
  AngularExtent forward_extent, backward_extent;
  forward.Finish(forward_extent);
  backward.Finish(backward_extent);
  ExtentPart origin;
  const std::int64_t zero[3] = {0, 0, 0};
  EXPECT_FALSE(origin.Add(zero, 1e-4));
  for (double step : {0.0, 0.01}) {  // fitted resolution (uses the counts) and a given one
    const auto expected = FitAngularGrid(reference, step, 64).value();
    for (const AngularExtent* merged : {&forward_extent, &backward_extent}) {
      EXPECT_EQ(merged->count(), reference.count());
      const auto grid = FitAngularGrid(*merged, step, 64).value();
      EXPECT_EQ(grid.azimuth_start(), expected.azimuth_start());
      EXPECT_EQ(grid.azimuth_step(), expected.azimuth_step());
      EXPECT_EQ(grid.zenith_start(), expected.zenith_start());
      EXPECT_EQ(grid.zenith_step(), expected.zenith_step());
      EXPECT_EQ(grid.columns(), expected.columns());
      EXPECT_EQ(grid.rows(), expected.rows());
      EXPECT_EQ(grid.wraps(), expected.wraps());
    }
  }
}

// Eight points on one ray, k·(195068, 32, 2611) quanta of 0.1 mm: one exact zenith, but their
// azimuths, computed from the rounded coordinates, differ by an ulp, and the one kept as the
// zenith extreme extends its column's azimuth range. The grid must not depend on which arrives
// first (found by review: with a first-come rule two of twelve orders gave different grids).
TEST(ExtentPart, PointsOfOneZenithGiveTheSameGridInAnyOrder) {
  std::vector<std::array<std::int64_t, 3>> points;
  for (std::int64_t k = 1; k <= 8; ++k)
    points.push_back({k * 195068, k * 32, k * 2611});
  const Direction first = DirectionOf(195068 * 1e-4, 32 * 1e-4, 2611 * 1e-4);
  for (int j = 0; j < 100; ++j) {  // points of higher zenith beside them
    const double t = first.azimuth + 0.001 + 0.3 * j / 100.0,
                 p = first.zenith + 0.05 + 0.5 * j / 100.0;
    points.push_back({std::llround(20 * std::sin(p) * std::cos(t) / 1e-4),
                      std::llround(20 * std::sin(p) * std::sin(t) / 1e-4),
                      std::llround(20 * std::cos(p) / 1e-4)});
  }
  std::mt19937_64 rng(9);
  double start = 0;
  for (int order = 0; order < 24; ++order) {
    std::shuffle(points.begin(), points.end(), rng);
    ExtentPart part;
    for (const auto& q : points)
      ASSERT_TRUE(part.Add(q.data(), 1e-4));
    AngularExtent extent;
    part.Finish(extent);
    const double azimuth_start = FitAngularGrid(extent, 0, 64).value().azimuth_start();
    if (order == 0) start = azimuth_start;
    EXPECT_EQ(azimuth_start, start) << "order " << order;
  }
}

}  // namespace
}  // namespace asbuilt
