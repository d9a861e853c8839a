#include "storage/tile_store.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <span>
#include <string>
#include <thread>

#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_writer.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::TempDir;

std::vector<std::uint8_t> Value(std::size_t size, std::uint8_t fill) {
  return std::vector<std::uint8_t>(size, fill);
}

TEST(TileStore, MissingArchiveIsNotFoundUnlessCreated) {
  TempDir dir;
  const auto missing = TileStore::Open(dir.Sub("a"), {});
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.status().code(), StatusCode::kNotFound);
  StoreOptions create;
  create.create = true;
  EXPECT_TRUE(TileStore::Open(dir.Sub("a"), create).ok());
  EXPECT_TRUE(TileStore::Open(dir.Sub("a"), {}).ok());
}

TEST(TileStore, BatchIsAppliedAtomicallyAndVisibleToLaterSnapshots) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  auto store = std::move(TileStore::Open(dir.Sub("a"), create).value());
  auto before = std::move(store->Snapshot().value());
  WriteBatch batch;
  batch.Put(Db::kTiles, "k1", Value(10, 1));
  batch.Put(Db::kTiles, "k2", Value(20, 2));
  batch.Put(Db::kLedger, "src", Value(3, 3));
  ASSERT_TRUE(store->Apply(batch).ok());
  // The older snapshot still sees the archive as it was.
  EXPECT_FALSE(before.Get(Db::kTiles, "k1")->has_value());
  auto after = std::move(store->Snapshot().value());
  ASSERT_TRUE(after.Get(Db::kTiles, "k2")->has_value());
  EXPECT_EQ((*after.Get(Db::kTiles, "k2"))->size(), 20u);
  EXPECT_EQ((**after.Get(Db::kLedger, "src"))[0], 3);
  int seen = 0;
  ASSERT_TRUE(after
                  .ForEach(Db::kTiles, {},
                           [&](auto, auto) {
                             ++seen;
                             return Status::Ok();
                           })
                  .ok());
  EXPECT_EQ(seen, 2);
}

// This process's resident pages of mapped files (kB), or -1 where /proc does not say.
long RssFileKb() {
  std::FILE* f = std::fopen("/proc/self/status", "r");
  if (!f) return -1;
  char line[256];
  long kb = -1;
  while (std::fgets(line, sizeof line, f))
    if (std::sscanf(line, "RssFile: %ld kB", &kb) == 1) break;
  std::fclose(f);
  return kb;
}

// 48 MiB of values read through the map are resident (RssFile); after ReleaseMappedPages they are
// not, and the spans of the open snapshot still read the same bytes.
TEST(TileStore, ReleasedMappedPagesLeaveTheResidentSetAndReadTheSameAfter) {
  TempDir dir;
  {
    StoreOptions create;
    create.create = true;
    auto store = std::move(TileStore::Open(dir.Sub("a"), create).value());
    WriteBatch batch;
    for (int i = 0; i < 48; ++i)
      batch.Put(Db::kTiles, "k" + std::to_string(i), Value(1 << 20, static_cast<std::uint8_t>(i)));
    ASSERT_TRUE(store->Apply(batch).ok());
  }
  StoreOptions read;
  read.read_only = true;
  auto store = std::move(TileStore::Open(dir.Sub("a"), read).value());
  auto snapshot = std::move(store->Snapshot().value());
  std::vector<std::span<const std::uint8_t>> values;
  auto sum = [&] {
    std::uint64_t total = 0;
    for (const auto& v : values)
      for (std::size_t i = 0; i < v.size(); i += 512)
        total += v[i];
    return total;
  };
  for (int i = 0; i < 48; ++i)
    values.push_back(**snapshot.Get(Db::kTiles, "k" + std::to_string(i)));
  const std::uint64_t expected = sum();
  EXPECT_EQ(expected, std::uint64_t{47 * 48 / 2} * 2048);
  const long resident = RssFileKb();
  if (resident < 0) GTEST_SKIP() << "no RssFile in /proc/self/status";
  store->ReleaseMappedPages();
  const long released = RssFileKb();
  EXPECT_LT(released, resident - 40 * 1024) << resident << " kB before, " << released << " after";
  EXPECT_EQ(sum(), expected);
}

TEST(TileStore, MapGrowsFromOneMebibyteToHoldHundredMebibytesExactlyOnce) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  create.initial_map_bytes = 1u << 20;
  auto store = std::move(TileStore::Open(dir.Sub("a"), create).value());
  TileWriter writer(*store, {.queue_bytes = 8u << 20,
                             .max_txn_bytes = 4u << 20,
                             .max_txn_delay = std::chrono::milliseconds(50)});
  constexpr int kBatches = 100;
  for (int b = 0; b < kBatches; ++b) {
    WriteBatch batch;
    for (int t = 0; t < 16; ++t) {
      const TileKey key{0, 0, static_cast<std::uint16_t>(b), static_cast<std::uint16_t>(t)};
      batch.Put(Db::kTiles, EncodeTileKey(key), Value(64 << 10, static_cast<std::uint8_t>(b)));
    }
    // A per-batch counter in the ledger: applying a batch twice would not be caught by puts of
    // the same key, so each batch also appends its own entry.
    batch.Put(Db::kLedger, "batch/" + std::to_string(b), Value(1, 1));
    ASSERT_TRUE(writer.Submit(std::move(batch)).ok());
  }
  ASSERT_TRUE(writer.Flush().ok());
  EXPECT_GT(store->map_growths(), 0u);
  EXPECT_GE(store->map_bytes(), 100u << 20);
  auto snapshot = std::move(store->Snapshot().value());
  int tiles = 0, ledger = 0;
  ASSERT_TRUE(snapshot
                  .ForEach(Db::kTiles, {},
                           [&](auto, auto value) {
                             EXPECT_EQ(value.size(), 64u << 10);
                             ++tiles;
                             return Status::Ok();
                           })
                  .ok());
  ASSERT_TRUE(snapshot
                  .ForEach(Db::kLedger, {},
                           [&](auto, auto) {
                             ++ledger;
                             return Status::Ok();
                           })
                  .ok());
  EXPECT_EQ(tiles, kBatches * 16);
  EXPECT_EQ(ledger, kBatches);
  EXPECT_LT(writer.transactions(), static_cast<std::uint64_t>(kBatches)) << "batches were grouped";
}

// Tiles (scan, layer, 0, col) for col in [0, count), each with a one-byte value.
void PutLayerTiles(TileStore& store, std::uint32_t scan, std::uint16_t layer, int count) {
  WriteBatch batch;
  for (int c = 0; c < count; ++c)
    batch.Put(Db::kTiles, EncodeTileKey({scan, layer, 0, static_cast<std::uint16_t>(c)}),
              Value(1, static_cast<std::uint8_t>(c)));
  ASSERT_TRUE(store.Apply(batch).ok());
}

TEST(TileStore, ForEachUntilStopsWhereAskedAndResumesFromAKey) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  auto store = std::move(TileStore::Open(dir.Sub("a"), create).value());
  PutLayerTiles(*store, 1, 2, 10);
  PutLayerTiles(*store, 1, 3, 4);  // another layer: outside the prefix
  auto snapshot = std::move(store->Snapshot().value());
  std::vector<std::uint16_t> seen;
  const auto prefix = LayerKeyPrefix(1, 2);
  ASSERT_TRUE(snapshot
                  .ForEachUntil(Db::kTiles, prefix, {},
                                [&](auto key, auto) -> Result<ReadSnapshot::Walk> {
                                  seen.push_back(DecodeTileKey(key)->tile_col);
                                  return seen.size() < 3 ? ReadSnapshot::Walk::kContinue
                                                         : ReadSnapshot::Walk::kStop;
                                })
                  .ok());
  EXPECT_EQ(seen, (std::vector<std::uint16_t>{0, 1, 2}));
  seen.clear();
  const auto from = EncodeTileKey({1, 2, 0, 7});
  ASSERT_TRUE(snapshot
                  .ForEachUntil(Db::kTiles, prefix, from,
                                [&](auto key, auto) -> Result<ReadSnapshot::Walk> {
                                  seen.push_back(DecodeTileKey(key)->tile_col);
                                  return ReadSnapshot::Walk::kContinue;
                                })
                  .ok());
  EXPECT_EQ(seen, (std::vector<std::uint16_t>{7, 8, 9})) << "ends at the prefix's last key";
  const Status failed = snapshot.ForEachUntil(
      Db::kTiles, prefix, {},
      [](auto, auto) -> Result<ReadSnapshot::Walk> { return Status::Corruption("bad entry"); });
  EXPECT_EQ(failed.code(), StatusCode::kCorruption);
}

TEST(TileStore, DeletePrefixRemovesOnlyThePrefixInBoundedTransactions) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  auto store = std::move(TileStore::Open(dir.Sub("a"), create).value());
  PutLayerTiles(*store, 1, 2, 25);
  PutLayerTiles(*store, 1, 3, 4);
  PutLayerTiles(*store, 2, 2, 4);
  auto before = std::move(store->Snapshot().value());
  const std::uint64_t txn_before = before.txn_id();
  { ReadSnapshot closed = std::move(before); }
  const auto deleted = store->DeletePrefix(Db::kTiles, LayerKeyPrefix(1, 2), 10);
  ASSERT_TRUE(deleted.ok()) << deleted.status().ToString();
  EXPECT_EQ(*deleted, 25u);
  auto after = std::move(store->Snapshot().value());
  EXPECT_EQ(after.txn_id(), txn_before + 3) << "25 keys in transactions of at most 10";
  int left = 0;
  ASSERT_TRUE(after
                  .ForEach(Db::kTiles, {},
                           [&](auto key, auto) {
                             const TileKey k = *DecodeTileKey(key);
                             EXPECT_FALSE(k.scan == 1 && k.layer == 2);
                             ++left;
                             return Status::Ok();
                           })
                  .ok());
  EXPECT_EQ(left, 8);
  { ReadSnapshot closed = std::move(after); }
  EXPECT_EQ(*store->DeletePrefix(Db::kTiles, ScanKeyPrefix(1)), 4u);
  EXPECT_EQ(*store->DeletePrefix(Db::kTiles, ScanKeyPrefix(1)), 0u);
}

TEST(ArchiveMeta, NextScanIdIsTheStoredCounterAndAtLeastOnePastEveryScan) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  auto store = std::move(OpenArchive(dir.Sub("a"), create).value());
  EXPECT_EQ(*ReadNextScanId(*store->Snapshot()), 0u);
  WriteBatch batch;
  ScanInfo scan;
  scan.id = 4;
  scan.name = "s";
  PutScan(batch, scan);
  ASSERT_TRUE(store->Apply(batch).ok());
  EXPECT_EQ(*ReadNextScanId(*store->Snapshot()), 5u);
  WriteBatch counter;
  PutNextScanId(counter, 9);  // scan ids 5..8 were used by scans since deleted
  ASSERT_TRUE(store->Apply(counter).ok());
  EXPECT_EQ(*ReadNextScanId(*store->Snapshot()), 9u);
}

TEST(ArchiveMeta, ScanRecordKeepsItsAttributesInOrderWithTypes) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  auto store = std::move(OpenArchive(dir.Sub("a"), create).value());
  ScanInfo scan;
  scan.id = 2;
  scan.attributes = {{"classification", ChannelType::kUint8, 1, "LAS classification"},
                     {"scan_angle", ChannelType::kInt16, 1, "LAS scan angle"},
                     {"wave_xyz", ChannelType::kFloat32, 3, "LAS waveform"},
                     {"wave_offset", ChannelType::kUint64, 1, "LAS wave offset"}};
  WriteBatch batch;
  PutScan(batch, scan);
  ASSERT_TRUE(store->Apply(batch).ok());
  auto read = ReadScan(*store->Snapshot(), 2);
  ASSERT_TRUE(read.ok() && read->has_value());
  EXPECT_EQ((*read)->attributes, scan.attributes);
}

TEST(TileStore, ReadOnlyStoreRefusesWrites) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  { ASSERT_TRUE(TileStore::Open(dir.Sub("a"), create).ok()); }
  StoreOptions read_only;
  read_only.read_only = true;
  auto store = std::move(TileStore::Open(dir.Sub("a"), read_only).value());
  WriteBatch batch;
  batch.Put(Db::kTiles, "k", Value(1, 1));
  EXPECT_EQ(store->Apply(batch).status().code(), StatusCode::kInvalidArgument);
}

TEST(ArchiveMeta, NewerFormatVersionIsRefusedWithBothVersions) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  {
    auto store = std::move(OpenArchive(dir.Sub("a"), create).value());
    WriteBatch batch;
    ArchiveSettings future;
    future.format_version = kFormatVersion + 6;
    PutSettings(batch, future);
    ASSERT_TRUE(store->Apply(batch).ok());
  }
  const auto reopened = OpenArchive(dir.Sub("a"), {});
  ASSERT_FALSE(reopened.ok());
  EXPECT_EQ(reopened.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(reopened.status().message().find(std::to_string(kFormatVersion + 6)),
            std::string::npos);
  EXPECT_NE(reopened.status().message().find("upgrade"), std::string::npos);
}

TEST(ArchiveMeta, AnOlderFormatIsMarkedCurrentOnlyWhenOpenedForWriting) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  {
    auto store = std::move(OpenArchive(dir.Sub("a"), create).value());
    WriteBatch batch;
    ArchiveSettings older;
    older.format_version = 1;  // one point per cell
    PutSettings(batch, older);
    ASSERT_TRUE(store->Apply(batch).ok());
  }
  auto version = [&] {
    auto store = std::move(OpenArchive(dir.Sub("a"), {.read_only = true}).value());
    auto snapshot = std::move(store->Snapshot().value());
    return ReadSettings(snapshot).value().format_version;
  };
  EXPECT_EQ(version(), 1u);  // reading changes nothing
  ASSERT_TRUE(OpenArchive(dir.Sub("a"), {}).ok());
  EXPECT_EQ(version(), kFormatVersion);
}

TEST(ArchiveMeta, ScansAndLayersRoundTrip) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  ArchiveSettings settings;
  settings.quantum = 5e-5;
  auto store = std::move(OpenArchive(dir.Sub("a"), create, settings).value());
  ScanInfo scan;
  scan.id = 7;
  scan.name = "hall-0";
  scan.columns = 1000;
  scan.rows = 500;
  scan.tile_size = 64;
  scan.pose[3] = 12.5;
  scan.stats.points = 4242;
  scan.stats.has_bbox = true;
  scan.stats.bbox_world = {1, 2, 3, 4, 5, 6};
  WriteBatch batch;
  PutScan(batch, scan);
  PutLayer(batch, {17, "normals", LayerKind::kValues});
  ASSERT_TRUE(store->Apply(batch).ok());
  auto snapshot = std::move(store->Snapshot().value());
  EXPECT_DOUBLE_EQ(ReadSettings(snapshot)->quantum, 5e-5);
  const auto scans = std::move(ReadScans(snapshot).value());
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_EQ(scans[0].name, "hall-0");
  EXPECT_EQ(scans[0].pose[3], 12.5);
  EXPECT_EQ(scans[0].stats.points, 4242u);
  EXPECT_EQ(scans[0].stats.bbox_world[5], 6);
  const auto layers = std::move(ReadLayers(snapshot).value());
  ASSERT_EQ(layers.size(), 2u);  // points (created with the archive) and normals
  EXPECT_EQ(layers[1].name, "normals");
  EXPECT_EQ(FindScan(scans, "7")->name, "hall-0");
  EXPECT_EQ(FindScan(scans, "hall-0")->id, 7u);
  EXPECT_EQ(FindScan(scans, "nope").status().code(), StatusCode::kNotFound);
}

TEST(TileStore, ConcurrentReadersSeeOnlyCommittedVersions) {
  TempDir dir;
  StoreOptions create;
  create.create = true;
  create.initial_map_bytes = 2u << 20;  // small, so growth happens while readers read
  auto store = std::move(TileStore::Open(dir.Sub("a"), create).value());
  constexpr int kTiles = 32, kVersions = 40;
  std::atomic<bool> done{false};
  std::atomic<long> reads{0}, bad{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < 4; ++r)
    readers.emplace_back([&, r] {
      // Reads while the writer writes, and once more after it is done (when every tile exists),
      // so each reader reads at least once however the threads are scheduled.
      for (bool last = false; !last;) {
        last = done.load();
        auto snapshot = store->Snapshot();
        if (!snapshot.ok()) {
          ++bad;
          continue;
        }
        const TileKey key{0, 0, 0, static_cast<std::uint16_t>((reads.load() + r) % kTiles)};
        auto value = snapshot->Get(Db::kTiles, EncodeTileKey(key));
        if (!value.ok()) {
          ++bad;
          continue;
        }
        if (!value->has_value()) continue;
        const auto tile = DecodePointTile(**value);
        // Every tile of version v holds v + 1 points whose x all equal v: a mix of versions or a
        // torn write would break that.
        if (!tile.ok() || tile->size() == 0) {
          ++bad;
          continue;
        }
        const std::int32_t version = tile->x[0];
        if (tile->size() != static_cast<std::size_t>(version) + 1) ++bad;
        for (std::int32_t x : tile->x)
          if (x != version) ++bad;
        ++reads;
      }
    });
  TileWriter writer(*store);
  for (int v = 0; v < kVersions; ++v) {
    WriteBatch batch;
    for (int t = 0; t < kTiles; ++t) {
      PointTile tile;
      tile.header = {{0, 0, 0, static_cast<std::uint16_t>(t)}, 64, 64};
      for (int i = 0; i <= v; ++i) {
        tile.cells.push_back(static_cast<std::uint32_t>(i));
        tile.x.push_back(v);
        tile.y.push_back(i);
        tile.z.push_back(-i);
        tile.intensity.push_back(1);
        tile.flags.push_back(0);
      }
      tile.rgb.assign(3 * tile.size(), 9);  // bulk, so the map has to grow
      batch.Put(Db::kTiles, EncodeTileKey(tile.header.key),
                *EncodePointTile(tile, {.zstd_level = 1}));
    }
    ASSERT_TRUE(writer.Submit(std::move(batch)).ok());
  }
  ASSERT_TRUE(writer.Flush().ok());
  done = true;
  for (auto& reader : readers)
    reader.join();
  EXPECT_EQ(bad.load(), 0);
  EXPECT_GE(reads.load(), 4);
}

}  // namespace
}  // namespace asbuilt
