#include "index/angular_grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(DirectionOf, InvertsTheSphericalCoordinatesOfSeed000) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> azimuth(-kPi + 1e-9, kPi), zenith(1e-6, kPi - 1e-6),
      range(0.1, 100.0);
  for (int i = 0; i < 1000; ++i) {
    const double t = azimuth(rng), p = zenith(rng), r = range(rng);
    // x = r cosθ sinφ, y = r sinθ sinφ, z = r cosφ (seed 000 §3.2)
    const Direction d =
        DirectionOf(r * std::cos(t) * std::sin(p), r * std::sin(t) * std::sin(p), r * std::cos(p));
    EXPECT_NEAR(d.azimuth, t, 1e-9);
    EXPECT_NEAR(d.zenith, p, 1e-9);
    EXPECT_NEAR(d.range, r, 1e-9 * r);
  }
  const Direction origin = DirectionOf(0, 0, 0);
  EXPECT_EQ(origin.range, 0.0);
}

TEST(AngularGrid, CellCentresRoundTripAndEdgesBelongInside) {
  auto grid = AngularGrid::Create(-0.5, 0.01, 120, 0.8, 0.02, 50, false);
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  for (std::uint32_t c = 0; c < grid->columns(); ++c)
    for (std::uint32_t r = 0; r < grid->rows(); ++r) {
      const Direction centre = grid->CentreOf({c, r});
      const auto cell = grid->CellOf(centre.azimuth, centre.zenith);
      ASSERT_TRUE(cell.has_value());
      EXPECT_EQ(*cell, (CellCoord{c, r}));
    }
  // The start edges are inside, the far edges belong to the last cell, beyond them is outside.
  EXPECT_EQ(grid->CellOf(-0.5, 0.8), (CellCoord{0, 0}));
  EXPECT_EQ(grid->CellOf(-0.5 + 1.2, 0.8 + 1.0), (CellCoord{119, 49}));
  EXPECT_FALSE(grid->CellOf(-0.5 + 1.25, 1.0).has_value());
  EXPECT_FALSE(grid->CellOf(-0.6, 1.0).has_value());
  EXPECT_FALSE(grid->CellOf(0.0, 0.7).has_value());
  EXPECT_FALSE(grid->CellOf(0.0, 1.9).has_value());
}

TEST(AngularGrid, WrappingGridClosesTheTurn) {
  auto grid = AngularGrid::Create(-kPi, 2 * kPi / 360, 360, 0, kPi / 180, 180, true);
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  EXPECT_EQ(grid->CellOf(-kPi, 0.5)->column, 0u);
  EXPECT_EQ(grid->CellOf(kPi, 0.5)->column, 0u);  // +π and -π are one direction
  EXPECT_EQ(grid->CellOf(kPi - 1e-9, 0.5)->column, 359u);
  for (std::uint32_t c = 0; c < 360; c += 7) {
    const Direction centre = grid->CentreOf({c, 90});
    EXPECT_GT(centre.azimuth, -kPi);
    EXPECT_LE(centre.azimuth, kPi);
    EXPECT_EQ(grid->CellOf(centre.azimuth, centre.zenith), (CellCoord{c, 90}));
  }
  EXPECT_FALSE(AngularGrid::Create(-kPi, 0.01, 100, 0, 0.01, 10, true).ok());  // does not close
  EXPECT_FALSE(AngularGrid::Create(0, 0, 10, 0, 0.01, 10, false).ok());
  EXPECT_FALSE(AngularGrid::Create(0, 0.01, 0, 0, 0.01, 10, false).ok());
}

TEST(AngularGrid, GridAcrossTheAzimuthSeamMapsBothSides) {
  // Starts at 170° and covers 20°: the cells past 180° hold azimuths near -180°.
  const double start = 170 * kPi / 180, step = kPi / 180;
  auto grid = AngularGrid::Create(start, step, 20, 1.0, step, 10, false);
  ASSERT_TRUE(grid.ok());
  EXPECT_EQ(grid->CellOf(175.5 * kPi / 180, 1.05)->column, 5u);
  EXPECT_EQ(grid->CellOf(-175.5 * kPi / 180, 1.05)->column, 14u);
  EXPECT_FALSE(grid->CellOf(0.0, 1.05).has_value());
}

// Directions of a regular lattice with spacing `step` over the given box.
AngularExtent Lattice(double az0, double az1, double ze0, double ze1, double step) {
  AngularExtent extent;
  for (double a = az0; a <= az1; a += step)
    for (double z = ze0; z <= ze1; z += step) {
      const double wrapped = a > kPi ? a - 2 * kPi : a;
      extent.Add(AngularExtent::BinOf(wrapped, z), wrapped, z);
    }
  return extent;
}

TEST(FitAngularGrid, ResolutionMatchesARegularLatticeAndTheExtentHoldsIt) {
  const double step = 0.1 * kPi / 180;  // 0.1°: 2000 x 1000 points
  const AngularExtent extent = Lattice(-1.0, -1.0 + 2000 * step, 0.6, 0.6 + 1000 * step, step);
  auto grid = FitAngularGrid(extent, 0, 64);
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  EXPECT_FALSE(grid->wraps());
  EXPECT_NEAR(grid->azimuth_step(), step, 0.05 * step);
  EXPECT_NEAR(grid->zenith_step(), step, 0.05 * step);
  const double cells = static_cast<double>(grid->columns()) * grid->rows();
  EXPECT_NEAR(cells / static_cast<double>(extent.count()), 1.0, 0.1);
  // The samples lie on a lattice whose phase puts them at the cells' centres (the old density
  // rule started the grid on the extremes themselves).
  EXPECT_NEAR(grid->azimuth_start(), -1.0 - step / 2, 1e-9);
  EXPECT_NEAR(grid->zenith_start(), 0.6 - step / 2, 1e-9);
  // The extremes are inside.
  EXPECT_TRUE(grid->CellOf(-1.0 + 2000 * step, 0.6 + 1000 * step - 1e-12).has_value());
}

TEST(FitAngularGrid, FullTurnWrapsAndExplicitResolutionIsKept) {
  const double step = 0.5 * kPi / 180;
  const AngularExtent extent = Lattice(-kPi + step / 2, kPi, 0.5, 2.5, step);
  auto grid = FitAngularGrid(extent, step, 64);
  ASSERT_TRUE(grid.ok()) << grid.status().ToString();
  EXPECT_TRUE(grid->wraps());
  EXPECT_EQ(grid->columns(), 720u);
  EXPECT_NEAR(grid->zenith_step(), step, 1e-15);
  EXPECT_NEAR(static_cast<double>(grid->columns()) * grid->azimuth_step(), 2 * kPi, 1e-12);
}

TEST(FitAngularGrid, ArcAcrossTheSeamStartsAfterTheLargestGap) {
  const double step = 0.25 * kPi / 180;
  const AngularExtent extent = Lattice(160 * kPi / 180, 200 * kPi / 180, 1.0, 1.3, step);
  auto grid = FitAngularGrid(extent, step, 64);
  ASSERT_TRUE(grid.ok());
  EXPECT_FALSE(grid->wraps());
  EXPECT_NEAR(grid->azimuth_start(), 160 * kPi / 180, 1e-9);
  EXPECT_NEAR(static_cast<double>(grid->columns()) * step, 40 * kPi / 180, 2 * step);
  EXPECT_TRUE(grid->CellOf(-170 * kPi / 180, 1.1).has_value());
  EXPECT_FALSE(grid->CellOf(0.0, 1.1).has_value());
}

// A cloud with no lattice (uniform random directions over a patch), each direction `copies` times.
AngularExtent RandomPatch(int points, int copies, bool shared_azimuths) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> azimuth(-1.0, 1.0), zenith(1.0, 2.0);
  AngularExtent extent;
  double last_azimuth = 0;
  for (int i = 0; i < points; ++i) {
    // shared_azimuths: pairs of distinct points on one vertical line (same azimuth, other zenith).
    const double a = shared_azimuths && i % 2 == 1 ? last_azimuth : azimuth(random);
    const double z = zenith(random);
    last_azimuth = a;
    for (int c = 0; c < copies; ++c)
      extent.Add(AngularExtent::BinOf(a, z), a, z);
  }
  return extent;
}

TEST(FitAngularGrid, PointsWrittenTwiceGetTheGridOfTheDistinctPoints) {
  const auto once = FitAngularGrid(RandomPatch(40000, 1, false), 0, 64);
  const auto twice = FitAngularGrid(RandomPatch(40000, 2, false), 0, 64);
  ASSERT_TRUE(once.ok() && twice.ok());
  EXPECT_GT(RandomPatch(40000, 2, false).spacing().RepeatedShare(), 0.45);
  const double cells_once = static_cast<double>(once->columns()) * once->rows();
  const double cells_twice = static_cast<double>(twice->columns()) * twice->rows();
  EXPECT_NEAR(cells_twice / cells_once, 1.0, 0.05);
  // Distinct points that share an azimuth are not repeats: the zenith sample tells them apart.
  AngularExtent shared = RandomPatch(40000, 1, true);
  EXPECT_LT(shared.spacing().RepeatedShare(), 0.01);
}

TEST(SpacingSample, RepeatedShareDoesNotDependOnHowTheCloudWasSplit) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> azimuth(-1.0, 1.0), zenith(1.0, 2.0);
  AngularExtent whole, parts[3];
  for (int i = 0; i < 30000; ++i) {
    const double a = azimuth(random), z = zenith(random);
    for (int c = 0; c < 2; ++c) {  // the two copies of a point land in different parts
      whole.Add(AngularExtent::BinOf(a, z), a, z);
      parts[(i + c) % 3].Add(AngularExtent::BinOf(a, z), a, z);
    }
  }
  AngularExtent forward, backward;
  for (int k = 0; k < 3; ++k) {
    forward.Merge(parts[k]);
    backward.Merge(parts[2 - k]);
  }
  const double share = whole.spacing().RepeatedShare();
  EXPECT_GT(share, 0.45);
  EXPECT_EQ(forward.spacing().RepeatedShare(), share);
  EXPECT_EQ(backward.spacing().RepeatedShare(), share);
}

TEST(FitAngularGrid, SparsePointsGetCoarseCellsAndHugeGridsAreCoarsened) {
  AngularExtent sparse;
  for (int i = 0; i < 10; ++i) {
    const double a = -kPi + 0.6 * i, z = 0.3 + 0.25 * i;
    sparse.Add(AngularExtent::BinOf(a, z), a, z);
  }
  auto grid = FitAngularGrid(sparse, 0, 16);
  ASSERT_TRUE(grid.ok());
  EXPECT_LT(static_cast<double>(grid->columns()) * grid->rows(),
            1000.0);  // not 0.2° cells for 10 points
  AngularExtent empty;
  EXPECT_FALSE(FitAngularGrid(empty, 0, 16).ok());
  // A microdegree resolution over a full sphere would exceed the tile key; it is coarsened.
  auto coarse = FitAngularGrid(Lattice(-kPi + 0.01, kPi, 0.01, kPi - 0.01, 0.01), 1e-8, 4);
  ASSERT_TRUE(coarse.ok()) << coarse.status().ToString();
  EXPECT_LE((coarse->columns() + 3) / 4, 65535u);
  EXPECT_LE(static_cast<double>(coarse->columns()) * coarse->rows(), 2147483648.0);
}

}  // namespace
}  // namespace asbuilt
