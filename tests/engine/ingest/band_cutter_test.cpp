// CutTiles: a band of cells into tiles — key order, cells row-major within a tile, offsets from the
// tile's first point, empty tiles left out unless kept (PTX), statistics from the stored values,
// and points too far apart for 32-bit offsets refused as bad input.
#include "engine/ingest/pipeline/band_cutter.hpp"

#include <gtest/gtest.h>

namespace asbuilt {
namespace {

constexpr std::array<double, 16> kIdentity = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

TileCut Cut(std::uint32_t tile, bool keep_empty) {
  TileCut cut;
  cut.scan_id = 7;
  cut.tile_size = tile;
  cut.quantum = 0.001;
  cut.pose = kIdentity;
  cut.pose[3] = 10;  // world = scanner + (10, 0, 0)
  cut.keep_empty_tiles = keep_empty;
  return cut;
}

TEST(BandCutter, CutsABandIntoTilesInKeyOrderWithRowMajorCellsAndOffsets) {
  // Columns 8..13 (a band starting at tile column 2 of tile 4) x rows 0..5: tiles of 4 x 4,
  // the last column and row of tiles partial.
  CellBand band(8, 6, 0, 6, true);
  const std::uint8_t rgb[3] = {1, 2, 3};
  const std::int64_t a[3] = {1000, 2000, 3000}, b[3] = {1500, 1990, 3010}, c[3] = {-40, 5, 9};
  band.Set(9, 1, a, 100, rgb);   // tile (0, 2), cell 1 * 4 + 1
  band.Set(8, 3, b, 200, rgb);   // tile (0, 2), cell 3 * 4 + 0
  band.Set(13, 5, c, 300, rgb);  // tile (1, 3), cell 1 * 2 + 1
  ScanStats stats;
  std::vector<PointTile> tiles;
  ASSERT_TRUE(CutTiles(band, 8, 14, Cut(4, false), stats, tiles).ok());
  ASSERT_EQ(tiles.size(), 2u);  // the two tiles without points are left out
  const PointTile& first = tiles[0];
  EXPECT_EQ(first.header.key, (TileKey{7, kPointsLayer, 0, 2}));
  EXPECT_EQ(first.header.width, 4);
  EXPECT_EQ(first.header.height, 4);
  EXPECT_EQ(first.cells, (std::vector<std::uint32_t>{5, 12}));
  EXPECT_EQ(first.origin, (std::array<std::int64_t, 3>{1000, 2000, 3000}));
  EXPECT_EQ(first.x, (std::vector<std::int32_t>{0, 500}));
  EXPECT_EQ(first.y, (std::vector<std::int32_t>{0, -10}));
  EXPECT_EQ(first.intensity, (std::vector<std::uint16_t>{100, 200}));
  EXPECT_EQ(first.rgb.size(), 6u);
  const PointTile& second = tiles[1];
  EXPECT_EQ(second.header.key, (TileKey{7, kPointsLayer, 1, 3}));
  EXPECT_EQ(second.header.width, 2);
  EXPECT_EQ(second.header.height, 2);
  EXPECT_EQ(second.cells, (std::vector<std::uint32_t>{3}));
  EXPECT_TRUE(second.Validate().ok());

  EXPECT_EQ(stats.points, 3u);
  EXPECT_TRUE(stats.has_bbox);
  EXPECT_DOUBLE_EQ(stats.bbox_scanner[0], -0.04);
  EXPECT_DOUBLE_EQ(stats.bbox_scanner[3], 1.5);
  EXPECT_DOUBLE_EQ(stats.bbox_world[0], 10 - 0.04);
  EXPECT_FLOAT_EQ(stats.intensity_min, 100.0f / 65535.0f);
  EXPECT_FLOAT_EQ(stats.intensity_max, 300.0f / 65535.0f);
}

TEST(BandCutter, KeepsEmptyTilesWhenAskedAndCutsOnlyTheColumnsAsked) {
  CellBand band(0, 8, 0, 4, false);
  const std::int64_t q[3] = {1, 2, 3};
  band.Set(6, 0, q, 0, nullptr);
  ScanStats stats;
  std::vector<PointTile> tiles;
  ASSERT_TRUE(CutTiles(band, 0, 4, Cut(4, true), stats, tiles).ok());
  ASSERT_EQ(tiles.size(), 1u);  // columns 0..3 only: an empty tile, kept
  EXPECT_EQ(tiles[0].size(), 0u);
  EXPECT_TRUE(tiles[0].rgb.empty());
  EXPECT_EQ(stats.points, 0u);
  EXPECT_FALSE(stats.has_bbox);
  ASSERT_TRUE(CutTiles(band, 4, 8, Cut(4, true), stats, tiles).ok());
  ASSERT_EQ(tiles.size(), 2u);
  EXPECT_EQ(tiles[1].header.key.tile_col, 1);
  EXPECT_EQ(tiles[1].cells, (std::vector<std::uint32_t>{2}));
  EXPECT_EQ(stats.points, 1u);
}

TEST(BandCutter, PointsTooFarApartForOneTileAreBadInput) {
  CellBand band(0, 4, 0, 4, false);
  const std::int64_t near[3] = {0, 0, 1}, far[3] = {std::int64_t{1} << 33, 0, 0};
  band.Set(0, 0, near, 0, nullptr);
  band.Set(3, 3, far, 0, nullptr);
  ScanStats stats;
  std::vector<PointTile> tiles;
  const Status status = CutTiles(band, 0, 4, Cut(4, false), stats, tiles);
  EXPECT_EQ(status.code(), StatusCode::kBadInput);
  EXPECT_NE(status.message().find("use a coarser --quantum"), std::string::npos)
      << status.message();
}

}  // namespace
}  // namespace asbuilt
