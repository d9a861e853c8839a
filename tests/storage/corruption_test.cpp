// Damage inside the store: a flipped byte or a truncated blob in a stored tile is named by key by
// VerifyArchive, and decoding what the store returns never yields wrong points.
#include <gtest/gtest.h>
#include <lmdb.h>

#include <functional>
#include <map>
#include <set>

#include "engine/archive/archive_verify.hpp"
#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_store.hpp"
#include "tests/support/numbered_batches.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::BatchLayout;
using testing::TempDir;

constexpr BatchLayout kLayout{.ring_rows = 4, .tiles_per_batch = 6, .tile_size = 8};

bool SamePoints(const PointTile& a, const PointTile& b) {
  return a.header.key == b.header.key && a.header.width == b.header.width &&
         a.header.height == b.header.height && a.quantum == b.quantum && a.origin == b.origin &&
         a.cells == b.cells && a.x == b.x && a.y == b.y && a.z == b.z &&
         a.intensity == b.intensity && a.flags == b.flags && a.rgb == b.rgb && a.range == b.range;
}

// Replaces the value of `key` in the `tiles` database with `damage(old value)` through LMDB
// itself, bypassing TileStore (as a bad disk or another program would).
void DamageWithLmdb(const std::string& path, const TileKey& tile,
                    const std::function<void(std::vector<std::uint8_t>&)>& damage) {
  MDB_env* env = nullptr;
  ASSERT_EQ(mdb_env_create(&env), 0);
  mdb_env_set_maxdbs(env, 4);
  ASSERT_EQ(mdb_env_open(env, path.c_str(), 0, 0644), 0);
  MDB_txn* txn = nullptr;
  MDB_dbi dbi;
  ASSERT_EQ(mdb_txn_begin(env, nullptr, 0, &txn), 0);
  ASSERT_EQ(mdb_dbi_open(txn, "tiles", 0, &dbi), 0);
  const auto key_bytes = EncodeTileKey(tile);
  MDB_val key{key_bytes.size(), const_cast<std::uint8_t*>(key_bytes.data())}, value;
  ASSERT_EQ(mdb_get(txn, dbi, &key, &value), 0);
  std::vector<std::uint8_t> bytes(static_cast<std::uint8_t*>(value.mv_data),
                                  static_cast<std::uint8_t*>(value.mv_data) + value.mv_size);
  damage(bytes);
  MDB_val replacement{bytes.size(), bytes.data()};
  ASSERT_EQ(mdb_put(txn, dbi, &key, &replacement, 0), 0);
  ASSERT_EQ(mdb_txn_commit(txn), 0);
  mdb_env_close(env);
}

TEST(Corruption, FlippedByteAndTruncatedBlobAreReportedByKeyAndNeverDecode) {
  TempDir dir;
  const std::string path = dir.Sub("a");
  std::map<TileKey, PointTile> stored;  // what each clean tile holds
  {
    auto store = OpenArchive(path, {.create = true});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    WriteBatch scan;
    PutScan(scan, testing::BatchScan(kLayout));
    ASSERT_TRUE((*store)->Apply(scan).ok());
    for (std::uint64_t b = 0; b < kLayout.ring_rows; ++b) {
      ASSERT_TRUE((*store)->Apply(testing::MakeBatch(kLayout, b)).ok());
      for (std::uint16_t col = 0; col < kLayout.tiles_per_batch; ++col) {
        PointTile tile = testing::BatchTile(kLayout, b, col);
        stored[tile.header.key] = std::move(tile);
      }
    }
  }
  const TileKey flipped_raw{0, kPointsLayer, 1, 2}, truncated_raw{0, kPointsLayer, 2, 3};
  const TileKey flipped_header{0, kPointsLayer, 3, 0}, truncated_header{0, kPointsLayer, 3, 1};
  const TileKey misplaced{0, kPointsLayer, 0, 5};
  // Through raw LMDB: a byte in the middle of the Zstd frame; the second half of the blob.
  ASSERT_NO_FATAL_FAILURE(
      DamageWithLmdb(path, flipped_raw, [](auto& blob) { blob[blob.size() / 2] ^= 0x5a; }));
  ASSERT_NO_FATAL_FAILURE(
      DamageWithLmdb(path, truncated_raw, [](auto& blob) { blob.resize(blob.size() / 2); }));
  {
    // Through TileStore::Apply: the checksum byte of the header flipped; a blob cut inside its
    // header; a valid blob of another tile stored under the wrong key.
    auto store = OpenArchive(path, {});
    ASSERT_TRUE(store.ok());
    WriteBatch damage;
    std::vector<std::uint8_t> blob = EncodePointTile(stored[flipped_header]).value();
    blob[16] ^= 0x01;
    damage.Put(Db::kTiles, EncodeTileKey(flipped_header), std::move(blob));
    blob = EncodePointTile(stored[truncated_header]).value();
    blob.resize(kBlobHeaderSize - 3);
    damage.Put(Db::kTiles, EncodeTileKey(truncated_header), std::move(blob));
    damage.Put(Db::kTiles, EncodeTileKey(misplaced),
               EncodePointTile(stored[{0, kPointsLayer, 0, 4}]).value());
    ASSERT_TRUE((*store)->Apply(damage).ok());
  }
  const std::set<TileKey> undecodable = {flipped_raw, truncated_raw, flipped_header,
                                         truncated_header};

  auto store = OpenArchive(path, {.read_only = true});
  ASSERT_TRUE(store.ok());
  const auto report = VerifyArchive(**store);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_TRUE(report->meta_problems.empty());
  EXPECT_EQ(report->tiles_checked, stored.size());
  std::map<TileKey, std::string> reported;
  for (const TileProblem& problem : report->tile_problems)
    reported[problem.key] = problem.problem;
  std::set<TileKey> expected = undecodable;
  expected.insert(misplaced);
  std::set<TileKey> reported_keys;
  for (const auto& [key, problem] : reported) {
    reported_keys.insert(key);
    EXPECT_FALSE(problem.empty()) << DescribeTileKey(key);
  }
  EXPECT_EQ(reported_keys, expected);
  EXPECT_NE(reported[misplaced].find("content of " + DescribeTileKey({0, kPointsLayer, 0, 4})),
            std::string::npos)
      << reported[misplaced];

  // What the store hands out: the damaged tiles fail to decode with kCorruption, every other
  // tile decodes to exactly its points.
  auto snapshot = (*store)->Snapshot();
  ASSERT_TRUE(snapshot.ok());
  for (const auto& [key, tile] : stored) {
    const auto value = snapshot->Get(Db::kTiles, EncodeTileKey(key));
    ASSERT_TRUE(value.ok() && value->has_value()) << DescribeTileKey(key);
    const auto decoded = DecodePointTile(**value);
    if (undecodable.count(key)) {
      ASSERT_FALSE(decoded.ok()) << DescribeTileKey(key) << " decoded although damaged";
      EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
    } else if (key == misplaced) {
      ASSERT_TRUE(decoded.ok());
      EXPECT_FALSE(decoded->header.key == key) << "a misplaced tile must show where it belongs";
    } else {
      ASSERT_TRUE(decoded.ok()) << DescribeTileKey(key) << ": " << decoded.status().ToString();
      EXPECT_TRUE(SamePoints(*decoded, tile)) << DescribeTileKey(key);
    }
  }
}

TEST(Corruption, NoByteFlipOrTruncationOfAStoredTileDecodesToWrongPoints) {
  // One tile with every optional column, stored in every damaged form: each byte xor 0xff, each
  // byte with one bit flipped, and each proper prefix. Whatever the store returns must either
  // fail with kCorruption or decode to exactly the original points; VerifyArchive must name
  // exactly the variants that fail.
  PointTile tile;
  tile.header = {{0, kPointsLayer, 0, 0}, 16, 16};
  tile.origin = {123456, -7890, 42};
  for (std::uint32_t cell = 0; cell < 256; cell += 3) {
    tile.cells.push_back(cell);
    tile.x.push_back(static_cast<std::int32_t>(cell * 17) - 2000);
    tile.y.push_back(static_cast<std::int32_t>(cell * cell) % 9973);
    tile.z.push_back(-static_cast<std::int32_t>(cell));
    tile.intensity.push_back(static_cast<std::uint16_t>(cell * 251));
    tile.flags.push_back(static_cast<std::uint8_t>(cell % 5 == 0 ? kFlagOutlier : 0));
    for (int channel = 0; channel < 3; ++channel)
      tile.rgb.push_back(static_cast<std::uint8_t>(cell + 80 * channel));
    tile.range.push_back(static_cast<float>(cell) * 0.25f);
  }
  const std::vector<std::uint8_t> blob = EncodePointTile(tile).value();
  ASSERT_GT(blob.size(), kBlobHeaderSize);

  // Variant v lives under scan 9 (no scan record: only decoding is checked), row v / 1000.
  std::vector<std::vector<std::uint8_t>> variants;
  for (std::size_t i = 0; i < blob.size(); ++i) {
    for (std::uint8_t mask : {std::uint8_t{0xff}, static_cast<std::uint8_t>(1u << (i % 8))}) {
      variants.push_back(blob);
      variants.back()[i] ^= mask;
    }
  }
  for (std::size_t length = 0; length < blob.size(); ++length)
    variants.emplace_back(blob.begin(), blob.begin() + static_cast<std::ptrdiff_t>(length));
  auto key_of = [](std::size_t v) {
    return TileKey{9, kPointsLayer, static_cast<std::uint16_t>(v / 1000),
                   static_cast<std::uint16_t>(v % 1000)};
  };

  TempDir dir;
  auto store = OpenArchive(dir.Sub("a"), {.create = true});
  ASSERT_TRUE(store.ok());
  WriteBatch batch;
  for (std::size_t v = 0; v < variants.size(); ++v)
    batch.Put(Db::kTiles, EncodeTileKey(key_of(v)), variants[v]);
  ASSERT_TRUE((*store)->Apply(batch).ok());

  std::set<TileKey> failing;
  std::size_t still_right = 0;
  {
    auto snapshot = (*store)->Snapshot();
    ASSERT_TRUE(snapshot.ok());
    for (std::size_t v = 0; v < variants.size(); ++v) {
      const auto value = snapshot->Get(Db::kTiles, EncodeTileKey(key_of(v)));
      ASSERT_TRUE(value.ok() && value->has_value());
      ASSERT_EQ((*value)->size(), variants[v].size());
      const auto decoded = DecodePointTile(**value);
      const bool truncated = variants[v].size() < blob.size();
      if (decoded.ok()) {
        ASSERT_FALSE(truncated) << "a blob cut to " << variants[v].size() << " bytes decoded";
        ASSERT_TRUE(SamePoints(*decoded, tile))
            << "variant " << v << " (byte " << v / 2 << " flipped) decoded to wrong points";
        ++still_right;
      } else {
        EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption) << "variant " << v;
        failing.insert(key_of(v));
      }
    }
  }
  // Flips inside the checksummed payload can never pass; only bits nobody reads may be ignored
  // (today: the blob header's unused flags field and an unused bit of the Zstd frame descriptor).
  EXPECT_LE(still_right, 2 * 8u) << still_right
                                 << " damaged variants decoded (to the right points)";

  const auto report = VerifyArchive(**store);
  ASSERT_TRUE(report.ok()) << report.status().ToString();
  EXPECT_EQ(report->tiles_checked, variants.size());
  std::set<TileKey> reported;
  for (const TileProblem& problem : report->tile_problems)
    reported.insert(problem.key);
  EXPECT_EQ(reported, failing);
  std::printf(
      "[ corrupt  ] %zu damaged variants of a %zu-byte blob: %zu rejected, %zu ignored "
      "(decoded to the right points)\n",
      variants.size(), blob.size(), failing.size(), still_right);
}

}  // namespace
}  // namespace asbuilt
