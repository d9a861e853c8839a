#include "engine/tiles/scan_reader.hpp"

#include <gtest/gtest.h>

#include "engine/tiles/halo_tiles.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"
#include "tests/support/scan_archive.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::MakeScanArchive;
using testing::TempDir;

testing::ScanArchive SmallArchive(const TempDir& dir) {
  testing::PtxScanSpec spec;
  spec.columns = 40;
  spec.rows = 30;
  return std::move(MakeScanArchive(dir.path().string(), spec, 16).value());  // 3 x 2 tiles
}

TEST(ScanReader, DecodesATileOnceThenServesItFromTheRecentFront) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  auto reader = std::move(ScanReader::Open(*archive.store, archive.scan, {}).value());
  const auto first = reader->Points({1, 2}).value();
  ASSERT_NE(first, nullptr);
  EXPECT_EQ(first->tile().header.key, (TileKey{archive.scan.id, kPointsLayer, 1, 2}));
  EXPECT_EQ(reader->Points({1, 2}).value(), first) << "the same decoded tile";
  EXPECT_EQ(reader->decoded(ScanReader::kPointsForm), 1u);
  auto uncached = std::move(ScanReader::Open(*archive.store, archive.scan, {.recent = 0}).value());
  ASSERT_TRUE(uncached->Points({1, 2}).ok());
  ASSERT_TRUE(uncached->Points({1, 2}).ok());
  EXPECT_EQ(uncached->decoded(ScanReader::kPointsForm), 2u) << "no cache, no front: decoded twice";
}

TEST(ScanReader, ReadersSharingACacheDecodeATileOnce) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  TileCache cache(64u << 20);
  auto snapshot = std::move(archive.store->Snapshot().value());
  const TileGrid grid = TileGrid::Create(archive.scan.columns, archive.scan.rows,
                                         archive.scan.tile_size, archive.scan.azimuth_wraps)
                            .value();
  ScanReader a(snapshot, archive.scan, grid, {.shared_cache = &cache, .recent = 0});
  ScanReader b(snapshot, archive.scan, grid, {.shared_cache = &cache, .recent = 0});
  ASSERT_NE(a.Points({0, 0}).value(), nullptr);
  ASSERT_NE(b.Points({0, 0}).value(), nullptr);
  EXPECT_EQ(a.decoded(ScanReader::kPointsForm), 1u);
  EXPECT_EQ(b.decoded(ScanReader::kPointsForm), 0u);
  EXPECT_EQ(cache.counters().hits, 1u);
}

TEST(ScanReader, ATileStoredUnderAnotherKeyIsCorruptionNamingBoth) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  {
    auto snapshot = std::move(archive.store->Snapshot().value());
    const std::vector<std::uint8_t> misplaced(
        (*snapshot.Get(Db::kTiles, EncodeTileKey({archive.scan.id, kPointsLayer, 0, 1})).value())
            .begin(),
        (*snapshot.Get(Db::kTiles, EncodeTileKey({archive.scan.id, kPointsLayer, 0, 1})).value())
            .end());
    WriteBatch batch;
    batch.Put(Db::kTiles, EncodeTileKey({archive.scan.id, kPointsLayer, 0, 0}), misplaced);
    { ReadSnapshot closed = std::move(snapshot); }
    ASSERT_TRUE(archive.store->Apply(batch).ok());
  }
  auto reader = std::move(ScanReader::Open(*archive.store, archive.scan, {}).value());
  const auto points = reader->Points({0, 0});
  ASSERT_FALSE(points.ok());
  EXPECT_EQ(points.status().code(), StatusCode::kCorruption);
  EXPECT_NE(points.status().message().find(DescribeTileKey({archive.scan.id, kPointsLayer, 0, 0})),
            std::string::npos);
  EXPECT_NE(points.status().message().find("holds the content of " +
                                           DescribeTileKey({archive.scan.id, kPointsLayer, 0, 1})),
            std::string::npos)
      << points.status().message();
}

TEST(ScanReader, AMissingLayerIsNotFoundWithTheHintAndAWrongKindIsRefused) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  auto reader = std::move(ScanReader::Open(*archive.store, archive.scan, {}).value());
  EXPECT_FALSE(reader->FindLayer("normals").value().has_value());
  const auto missing = reader->RequireLayer("normals", LayerKind::kValues, "run asbuilt normals");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_EQ(missing.status().message(),
            "layer 'normals' does not exist in this archive (run asbuilt normals)");
  const auto points = reader->RequireLayer("points", LayerKind::kValues);
  ASSERT_FALSE(points.ok());
  EXPECT_EQ(points.status().code(), StatusCode::kInvalidArgument);
  EXPECT_EQ(reader->RequireLayer("points", LayerKind::kPoints).value().id, kPointsLayer);
}

TEST(ScanReader, AValueTileMustHoldOneValuePerPointAndAMissingOneNamesTheLayer) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  const LayerInfo layer{20, "extra", LayerKind::kValues};
  {
    WriteBatch batch;
    PutLayer(batch, layer);
    LayerTile tile;
    tile.header = {{archive.scan.id, layer.id, 0, 0}, 16, 16};
    tile.count = 3;
    tile.channels.push_back({"v", 1, std::vector<float>(3, 1.0f)});
    batch.Put(Db::kTiles, EncodeTileKey(tile.header.key), EncodeLayerTile(tile).value());
    ASSERT_TRUE(archive.store->Apply(batch).ok());
  }
  auto reader = std::move(ScanReader::Open(*archive.store, archive.scan, {}).value());
  const auto wrong = reader->ReadValues(layer, {0, 0}, 7);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.status().code(), StatusCode::kCorruption);
  EXPECT_NE(wrong.status().message().find("holds 3 values for the 7 points"), std::string::npos)
      << wrong.status().message();
  EXPECT_EQ(reader->ReadValues(layer, {0, 0}, 3).value().count, 3u);
  const auto missing = reader->ReadValues(layer, {1, 1}, 3, "run the job");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  EXPECT_NE(missing.status().message().find("layer 'extra' has no"), std::string::npos);
  EXPECT_NE(missing.status().message().find("(run the job)"), std::string::npos);
  const std::vector<bool> present = reader->PresentTiles(layer.id).value();
  EXPECT_EQ(std::count(present.begin(), present.end(), true), 1);
  EXPECT_TRUE(present[0]);
}

TEST(ScanReader, HaloGivesTheDecodedTilesOfHaloTilesInTheirOrder) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  auto reader = std::move(ScanReader::Open(*archive.store, archive.scan, {}).value());
  std::vector<TileCoord> coords;
  std::vector<std::shared_ptr<const DecodedPoints>> tiles;
  ASSERT_TRUE(reader->Halo({1, 1}, 1, coords, tiles).ok());
  EXPECT_EQ(coords, HaloTiles(reader->grid(), {1, 1}, 1));
  ASSERT_EQ(tiles.size(), coords.size());
  for (std::size_t i = 0; i < coords.size(); ++i) {
    ASSERT_NE(tiles[i], nullptr);
    EXPECT_EQ(tiles[i]->tile().header.key.tile_row, coords[i].row);
    EXPECT_EQ(tiles[i]->tile().header.key.tile_col, coords[i].col);
  }
  ASSERT_TRUE(reader->Halo({1, 1}, 0, coords, tiles).ok());
  EXPECT_EQ(coords.size(), 1u);
}

TEST(ScanReader, ADerivedFormIsBuiltOnceAndATileThatIsNotStoredOnlyOnce) {
  TempDir dir;
  const auto archive = SmallArchive(dir);
  auto reader = std::move(
      ScanReader::Open(*archive.store, archive.scan, {.cache_bytes = 1u << 20, .recent = 0})
          .value());
  struct Built final : CachedTile {
    std::size_t MemoryBytes() const override { return 64; }
  };
  int builds = 0;
  const auto build = [&]() -> Result<TileHandle> {
    ++builds;
    return TileHandle(std::make_shared<Built>());
  };
  const auto absent = [&]() -> Result<TileHandle> {
    ++builds;
    return TileHandle();
  };
  const TileForm form = ScanReader::kFirstDerivedForm;
  ASSERT_NE(reader->Derived(form, kPointsLayer, {0, 0}, build).value(), nullptr);
  ASSERT_NE(reader->Derived(form, kPointsLayer, {0, 0}, build).value(), nullptr);
  EXPECT_EQ(builds, 1) << "the second comes from the cache";
  EXPECT_EQ(reader->Derived(form, 30, {0, 1}, absent).value(), nullptr);
  EXPECT_EQ(reader->Derived(form, 30, {0, 1}, absent).value(), nullptr);
  EXPECT_EQ(builds, 2) << "a tile found absent is remembered";
  EXPECT_EQ(reader->decoded(form), 1u);
  EXPECT_EQ(reader->TouchedTiles(), (std::vector<TileCoord>{{0, 0}}));
}

}  // namespace
}  // namespace asbuilt
