// CutTiles: a band of cells into tiles — key order, cells row-major within a tile, offsets from the
// tile's first point, empty tiles left out unless kept (PTX), statistics from the stored values,
// and points too far apart for 32-bit offsets refused as bad input.
#include "engine/ingest/pipeline/band_cutter.hpp"

#include <gtest/gtest.h>

#include <cstring>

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

// Each point's attribute record follows it: into its cell, behind a nearer point (stacked, nearest
// first, whichever order and whichever threads' runs the offers come in), into the attribute tile
// in the point tile's order.
TEST(BandCutter, AttributeTilesHoldEachPointsRecordInThePointTilesOrder) {
  TileCut cut = Cut(4, false);
  ASSERT_TRUE(cut.attributes.Add("id", ChannelType::kUint16, 1, "test"));
  ASSERT_TRUE(cut.attributes.Add("pair", ChannelType::kInt8, 2, "test"));
  const std::uint32_t a = cut.attributes.record_bytes();
  ASSERT_EQ(a, 4u);
  // Cell (1, 1) gets ranges 3, 1, 2 (ids 30, 10, 20); cell (2, 0) ranges 5, 4 (ids 50, 40).
  const std::int64_t q[5][3] = {{3, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 5, 0}, {0, 4, 0}};
  const std::uint32_t cells[5][2] = {{1, 1}, {1, 1}, {1, 1}, {2, 0}, {2, 0}};
  const std::uint16_t ids[5] = {30, 10, 20, 50, 40};
  for (const bool reversed : {false, true}) {
    CellBand band(0, 4, 0, 4, false, a);
    StackedRun runs[2];
    for (int n = 0; n < 5; ++n) {
      const int i = reversed ? 4 - n : n;
      std::uint8_t record[4];
      std::memcpy(record, &ids[i], 2);
      record[2] = static_cast<std::uint8_t>(-i);
      record[3] = static_cast<std::uint8_t>(i);
      band.Offer(cells[i][0], cells[i][1], q[i], 0, nullptr, record, runs[n % 2]);
    }
    band.AddStacked(std::move(runs[1]));
    band.AddStacked(std::move(runs[0]));
    ScanStats stats;
    std::vector<PointTile> tiles;
    std::vector<LayerTile> attributes;
    ASSERT_TRUE(CutTiles(band, 0, 4, cut, stats, tiles, &attributes).ok());
    ASSERT_EQ(tiles.size(), 1u);
    ASSERT_EQ(attributes.size(), 1u);
    EXPECT_EQ(attributes[0].header.key.layer, kAttributesLayer);
    EXPECT_EQ(attributes[0].count, 5u);
    // Row 0 first: cell (2, 0) nearest first, then cell (1, 1).
    EXPECT_EQ(tiles[0].cells, (std::vector<std::uint32_t>{2, 2, 5, 5, 5}));
    const auto& id = std::get<std::vector<std::uint16_t>>(attributes[0].Find("id")->values);
    EXPECT_EQ(id, (std::vector<std::uint16_t>{40, 50, 10, 20, 30})) << reversed;
    const auto& pair = std::get<std::vector<std::int8_t>>(attributes[0].Find("pair")->values);
    EXPECT_EQ(pair, (std::vector<std::int8_t>{-4, 4, -3, 3, -1, 1, -2, 2, 0, 0})) << reversed;
  }
}

}  // namespace
}  // namespace asbuilt
