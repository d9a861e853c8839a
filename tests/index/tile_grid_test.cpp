#include "index/tile_grid.hpp"

#include <gtest/gtest.h>

#include <set>

namespace asbuilt {
namespace {

TEST(TileGrid, EveryCellMapsToOneTileSlotAndBack) {
  const TileGrid grid = *TileGrid::Create(100, 37, 16, true);
  EXPECT_EQ(grid.tile_cols(), 7);
  EXPECT_EQ(grid.tile_rows(), 3);
  std::set<std::tuple<int, int, std::uint32_t>> slots;
  for (std::uint32_t row = 0; row < 37; ++row)
    for (std::uint32_t column = 0; column < 100; ++column) {
      const CellCoord cell{column, row};
      const TileCoord tile = grid.TileOf(cell);
      const std::uint32_t index = grid.CellIndexInTile(cell);
      ASSERT_LT(index, grid.TileWidth(tile) * grid.TileHeight(tile));
      EXPECT_EQ(grid.CellAt(tile, index), cell);
      EXPECT_TRUE(slots.insert({tile.row, tile.col, index}).second);
    }
  EXPECT_EQ(slots.size(), 3700u);
  EXPECT_EQ(grid.TileWidth({0, 6}), 4u);   // 100 = 6 * 16 + 4
  EXPECT_EQ(grid.TileHeight({2, 0}), 5u);  // 37 = 2 * 16 + 5
}

TEST(TileGrid, AzimuthWrapsButZenithDoesNot) {
  const TileGrid wrapping = *TileGrid::Create(64, 64, 16, true);
  EXPECT_EQ(wrapping.Neighbour({1, 0}, 3), (TileCoord{1, 3}));  // west of column 0 is the last
  EXPECT_EQ(wrapping.Neighbour({1, 3}, 4), (TileCoord{1, 0}));  // east of the last is column 0
  EXPECT_EQ(wrapping.Neighbour({0, 0}, 0), std::nullopt);       // nothing above the top row
  EXPECT_EQ(wrapping.Neighbour({3, 2}, 6), std::nullopt);       // nothing below the bottom row
  EXPECT_EQ(wrapping.Neighbour({2, 0}, 5), (TileCoord{3, 3}));

  const TileGrid open = *TileGrid::Create(64, 64, 16, false);
  EXPECT_EQ(open.Neighbour({1, 0}, 3), std::nullopt);
  EXPECT_EQ(open.Neighbour({1, 3}, 4), std::nullopt);
  EXPECT_EQ(open.Neighbour({1, 1}, 7), (TileCoord{2, 2}));
}

TEST(TileGrid, NeighbourCodesAreMutuallyInverse) {
  const TileGrid grid = *TileGrid::Create(80, 80, 16, true);
  for (int code = 0; code < 8; ++code) {
    const auto there = grid.Neighbour({2, 2}, code);
    ASSERT_TRUE(there.has_value());
    EXPECT_EQ(grid.Neighbour(*there, 7 - code), (TileCoord{2, 2})) << code;
  }
}

TEST(TileGrid, RejectsDegenerateGrids) {
  EXPECT_EQ(TileGrid::Create(0, 10, 16, false).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(TileGrid::Create(10, 10, 2, false).status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(TileGrid::Create(4'000'000, 10, 4, false).status().code(),
            StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
