#include "engine/tiles/decoded_points.hpp"

#include <gtest/gtest.h>

#include "storage/archive_meta.hpp"

namespace asbuilt {
namespace {

// A 4 x 2 tile: cell 1 holds three points (nearest first), cell 5 one, cell 6 two.
PointTile StackedTile() {
  PointTile tile;
  tile.header = {{0, kPointsLayer, 0, 0}, 4, 2};
  const std::uint32_t cells[] = {1, 1, 1, 5, 6, 6};
  for (std::uint32_t i = 0; i < 6; ++i) {
    const std::int64_t q[3] = {1000 + std::int64_t{i}, 0, 0};
    EXPECT_TRUE(AppendPoint(tile, q, cells[i], 0, nullptr).ok());
  }
  return tile;
}

TEST(DecodedPoints, ACellNamesItsFirstPoint) {
  const DecodedPoints points(StackedTile());
  EXPECT_EQ(points.PointAt(0), -1);
  EXPECT_EQ(points.PointAt(1), 0);
  EXPECT_EQ(points.PointAt(5), 3);
  EXPECT_EQ(points.PointAt(6), 4);
  EXPECT_EQ(points.PointAt(7), -1);
}

TEST(DecodedPoints, StackedPointsFollowTheirCellsLatticePoint) {
  const DecodedPoints points(StackedTile());
  const bool lattice[] = {true, false, false, true, true, false};
  const std::size_t end[] = {3, 3, 3, 4, 6, 6};
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(points.IsLatticePoint(i), lattice[i]) << i;
    EXPECT_EQ(points.CellEnd(i), end[i]) << i;
  }
}

}  // namespace
}  // namespace asbuilt
