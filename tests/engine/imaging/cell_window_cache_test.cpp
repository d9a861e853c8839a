// The decoded cells CellWindows share through a TileCache (the studio's views and picks): a
// second window over the same tiles decodes none and reads the same values, a window that needs
// another channel decodes that tile again and adds the channel, points are kept for picks, a
// window on a snapshot older than the cache's last invalidation caches nothing, and a view or a
// pick from the cache is the one decoded afresh, byte for byte.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numbers>

#include "engine/imaging/cell_window.hpp"
#include "engine/imaging/pick.hpp"
#include "engine/imaging/view_render.hpp"
#include "index/perspective.hpp"
#include "storage/tile_cache.hpp"
#include "tests/engine/imaging/synthetic_scan.hpp"

namespace asbuilt {
namespace {

using namespace synthetic_scan;  // NOLINT: the scan these tests render

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<TileCoord> TilesOfRows(const TileGrid& grid, std::uint16_t first, std::uint16_t last) {
  std::vector<TileCoord> tiles;
  for (std::uint16_t r = first; r <= last; ++r)
    for (std::uint16_t c = 0; c < grid.tile_cols(); ++c)
      tiles.push_back({r, c});
  return tiles;
}

std::unique_ptr<CellWindow> Window(const TileStore& store, const ScanInfo& scan,
                                   std::vector<CellChannel> channels, TileCache* cache,
                                   bool points = false) {
  CellWindowOptions options;
  options.channels = std::move(channels);
  options.surface_guard = false;
  options.keep_points = points;
  options.shared_cache = cache;
  return std::move(CellWindow::Open(store, scan, options).value());
}

// Every value of channel `channel` of the cells of tile rows 0..1 (NaN compared as equal).
void ExpectSameValues(const CellWindow& a, std::size_t ca, const CellWindow& b, std::size_t cb,
                      int components) {
  for (std::uint32_t row = 0; row < 2 * kTile; ++row)
    for (std::uint32_t column = 0; column < kColumns; ++column) {
      const float* va = a.Values({column, row}, ca);
      const float* vb = b.Values({column, row}, cb);
      ASSERT_EQ(va == nullptr, vb == nullptr) << column << "," << row;
      for (int k = 0; va && k < components; ++k)
        EXPECT_EQ(va[k], vb[k]) << column << "," << row;
    }
}

TEST(CellWindowCache, ASecondWindowTakesTheCellsAndDecodesOnlyForAChannelTheCacheLacks) {
  Fixture f;
  f.Build(/*normals=*/true);
  auto store = f.Open();
  TileCache cache(64ull << 20);
  const auto fresh =
      Window(*store, f.scan, {CellChannel::kLogIntensity, CellChannel::kNormal}, nullptr, true);
  const std::vector<TileCoord> tiles = TilesOfRows(fresh->grid(), 0, 1);
  ASSERT_TRUE(fresh->Keep(tiles).ok());

  const auto first = Window(*store, f.scan, {CellChannel::kLogIntensity}, &cache);
  ASSERT_TRUE(first->Keep(tiles).ok());
  EXPECT_EQ(first->tiles_read(), tiles.size());
  EXPECT_EQ(first->tiles_from_cache(), 0u);
  EXPECT_EQ(cache.counters().entries, tiles.size());
  const auto second = Window(*store, f.scan, {CellChannel::kLogIntensity}, &cache);
  ASSERT_TRUE(second->Keep(tiles).ok());
  EXPECT_EQ(second->tiles_from_cache(), tiles.size());
  ExpectSameValues(*second, 0, *fresh, 0, 1);

  // The normals are not in the cache: decoded, then added beside the intensities.
  const auto normals =
      Window(*store, f.scan, {CellChannel::kNormal, CellChannel::kLogIntensity}, &cache);
  ASSERT_TRUE(normals->Keep(tiles).ok());
  EXPECT_EQ(normals->tiles_from_cache(), 0u);
  ExpectSameValues(*normals, 0, *fresh, 1, 3);
  ExpectSameValues(*normals, 1, *fresh, 0, 1);
  const auto again = Window(*store, f.scan, {CellChannel::kNormal}, &cache);
  ASSERT_TRUE(again->Keep(tiles).ok());
  EXPECT_EQ(again->tiles_from_cache(), tiles.size());
  ExpectSameValues(*again, 0, *fresh, 1, 3);

  // The points a pick keeps: decoded once, then taken; the same points as a window of its own.
  const auto points = Window(*store, f.scan, {}, &cache, true);
  ASSERT_TRUE(points->Keep(tiles).ok());
  EXPECT_EQ(points->tiles_from_cache(), 0u);
  const auto cached_points = Window(*store, f.scan, {}, &cache, true);
  ASSERT_TRUE(cached_points->Keep(tiles).ok());
  EXPECT_EQ(cached_points->tiles_from_cache(), tiles.size());
  for (std::uint32_t row = 0; row < 2 * kTile; ++row)
    for (std::uint32_t column = 0; column < kColumns; ++column) {
      const auto a = cached_points->Point({column, row}), b = fresh->Point({column, row});
      ASSERT_EQ(a.has_value(), Returns(column, row)) << column << "," << row;
      ASSERT_EQ(a.has_value(), b.has_value());
      if (!a) continue;
      EXPECT_EQ(a->position, b->position);
      EXPECT_EQ(a->range, b->range);
      EXPECT_EQ(a->intensity, b->intensity);
    }
  // A window's byte budget holds whether its cells were decoded or taken from the cache.
  CellWindowOptions small;
  small.channels = {CellChannel::kLogIntensity};
  small.surface_guard = false;
  small.shared_cache = &cache;
  small.budget_bytes = 4096;
  auto tight = std::move(CellWindow::Open(*store, f.scan, small).value());
  EXPECT_EQ(tight->Keep(tiles).code(), StatusCode::kUnsupported);
}

TEST(CellWindowCache, AWindowOnASnapshotOlderThanTheInvalidationCachesNothing) {
  Fixture f;
  f.Build();
  auto store = std::move(OpenArchive(f.archive, {}).value());
  TileCache cache(64ull << 20);
  const auto old = Window(*store, f.scan, {CellChannel::kLogIntensity}, &cache);
  WriteBatch write;  // another writer's commit, after `old` took its snapshot
  write.Put(Db::kMeta, "cell-window-cache-test", std::vector<std::uint8_t>{1});
  const std::uint64_t txn = store->Apply(write).value();
  cache.Invalidate(TileKey{}, txn);  // as the studio drops it: the bar raised, then cleared
  cache.Clear();
  const std::vector<TileCoord> tiles = TilesOfRows(old->grid(), 0, 0);
  ASSERT_TRUE(old->Keep(tiles).ok());
  EXPECT_EQ(cache.counters().entries, 0u);
  EXPECT_EQ(cache.counters().rejected_stale, tiles.size());
  const auto next = Window(*store, f.scan, {CellChannel::kLogIntensity}, &cache);
  ASSERT_TRUE(next->Keep(tiles).ok());
  EXPECT_EQ(next->tiles_from_cache(), 0u);
  EXPECT_EQ(cache.counters().entries, tiles.size());
}

TEST(CellWindowCache, AViewAndAPickFromTheCacheAreTheOnesDecodedAfresh) {
  Fixture f;
  f.Build();
  auto store = f.Open();
  TileCache cache(64ull << 20);
  const auto camera = PerspectiveCamera::Create(30 * kDeg, 10 * kDeg, 60 * kDeg, 120, 80).value();
  std::string bytes[3];
  std::uint64_t from_cache[3] = {}, read[3] = {};
  for (int i = 0; i < 3; ++i) {
    ViewOptions options;
    options.output = f.dir.Sub("v" + std::to_string(i) + ".png");
    options.shading = Shading{};
    options.shading->kind = ImageKind::kReflectance;
    options.shading->lo = std::log(1000 / 65535.0);
    options.shading->hi = std::log(60000 / 65535.0);
    options.cells_cache = i == 0 ? nullptr : &cache;
    const auto summary = RenderView(*store, f.scan, camera, options, nullptr);
    ASSERT_TRUE(summary.ok()) << summary.status().ToString();
    bytes[i] = ReadBytes(options.output);
    from_cache[i] = summary->tiles_from_cache;
    read[i] = summary->tiles_read;
  }
  EXPECT_EQ(bytes[1], bytes[0]);
  EXPECT_EQ(bytes[2], bytes[0]);
  EXPECT_EQ(from_cache[1], 0u);
  EXPECT_GT(read[2], 0u);
  EXPECT_EQ(from_cache[2], read[2]);
  const ScanLattice lattice = ScanLattice::FromScan(f.scan).value();
  const Vec3 ray = UnitDirection(lattice.AnglesAt({77, 3}));
  for (int i = 0; i < 2; ++i) {
    const auto cached = Pick(*store, f.scan, ray, 2, std::nullopt, &cache);
    const auto own = Pick(*store, f.scan, ray, 2, std::nullopt);
    ASSERT_TRUE(cached.ok() && own.ok());
    ASSERT_TRUE(cached->point && own->point);
    EXPECT_EQ(cached->point->cell, own->point->cell);
    EXPECT_EQ(cached->point->position, own->point->position);
    EXPECT_EQ(cached->world, own->world);
  }
}

}  // namespace
}  // namespace asbuilt
