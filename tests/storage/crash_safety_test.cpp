// Crash safety of the tile store: a writer process SIGKILLed at random moments leaves only whole
// committed batches, and the reader slot of a killed reader process is cleared so its snapshot
// no longer pins space.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <random>
#include <thread>

#include "engine/archive/archive_verify.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"
#include "storage/tile_writer.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/numbered_batches.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::BatchLayout;
using testing::ChildProcess;
using testing::Pipe;
using testing::TempDir;

constexpr std::uint64_t kSmallMap = 256u << 10;  // small, so the map grows in the writers too

// Child: appends numbered batches to the archive forever (until killed), through a TileWriter or
// straight through TileStore::Apply (1 to 3 batches a transaction); reports every committed batch
// id on `commits`. Returns non-zero on any failure (and says why on stderr).
int WriteBatchesUntilKilled(const std::string& path, const BatchLayout& layout, bool use_writer,
                            Pipe& commits) {
  auto store = OpenArchive(path, {.initial_map_bytes = kSmallMap});
  if (!store.ok()) {
    std::fprintf(stderr, "child: open: %s\n", store.status().ToString().c_str());
    return 3;
  }
  std::uint64_t next = 0;
  {
    auto snapshot = (*store)->Snapshot();
    if (!snapshot.ok()) return 3;
    next = testing::CheckBatches(*snapshot, layout).committed;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  if (use_writer) {
    TileWriter writer(**store, {.queue_bytes = 64u << 10,
                                .max_txn_bytes = 16u << 10,
                                .max_txn_delay = std::chrono::milliseconds(2)});
    for (std::uint64_t b = next; std::chrono::steady_clock::now() < deadline; ++b) {
      const Status submitted =
          writer.Submit(testing::MakeBatch(layout, b), [&commits, b] { commits.Write(&b, 8); });
      if (!submitted.ok()) {
        std::fprintf(stderr, "child: submit: %s\n", submitted.ToString().c_str());
        return 4;
      }
    }
    return 5;  // never killed: the parent failed to
  }
  for (std::uint64_t b = next; std::chrono::steady_clock::now() < deadline;) {
    std::vector<WriteBatch> group;
    for (std::uint64_t i = 0; i <= b % 3; ++i)
      group.push_back(testing::MakeBatch(layout, b + i));
    std::vector<const WriteBatch*> pointers;
    for (const WriteBatch& batch : group)
      pointers.push_back(&batch);
    const auto applied = (*store)->Apply(pointers);
    if (!applied.ok()) {
      std::fprintf(stderr, "child: apply: %s\n", applied.status().ToString().c_str());
      return 4;
    }
    for (std::size_t i = 0; i < group.size(); ++i, ++b)
      commits.Write(&b, 8);
  }
  return 5;
}

// The check the SIGKILL test relies on does catch a partial batch, in either direction.
TEST(CrashSafety, BatchCheckDetectsPartialBatches) {
  const BatchLayout layout;
  TempDir dir;
  auto store = TileStore::Open(dir.Sub("a"), {.create = true});
  ASSERT_TRUE(store.ok());
  for (std::uint64_t b = 0; b < 20; ++b)
    ASSERT_TRUE((*store)->Apply(testing::MakeBatch(layout, b)).ok());
  {
    auto snapshot = (*store)->Snapshot();
    const testing::BatchCheck check = testing::CheckBatches(*snapshot, layout);
    EXPECT_TRUE(check.ok()) << check.Describe();
    EXPECT_EQ(check.committed, 20u);
  }
  // Batch 20 without its ledger entry and with only some tiles.
  WriteBatch tiles_only;
  for (std::uint16_t col = 0; col < 2; ++col) {
    const PointTile tile = testing::BatchTile(layout, 20, col);
    tiles_only.Put(Db::kTiles, EncodeTileKey(tile.header.key), EncodePointTile(tile).value());
  }
  ASSERT_TRUE((*store)->Apply(tiles_only).ok());
  {
    auto snapshot = (*store)->Snapshot();
    EXPECT_FALSE(testing::CheckBatches(*snapshot, layout).ok());
  }
  ASSERT_TRUE((*store)->Apply(testing::MakeBatch(layout, 20)).ok());
  {
    auto snapshot = (*store)->Snapshot();
    const testing::BatchCheck check = testing::CheckBatches(*snapshot, layout);
    EXPECT_TRUE(check.ok()) << check.Describe();
    EXPECT_EQ(check.committed, 21u);
  }
  // A committed batch (20, in ring row 4) missing a tile, then with an older batch's tile there.
  const PointTile old_tile = testing::BatchTile(layout, 4, 5);
  WriteBatch damage;
  damage.Delete(Db::kTiles, EncodeTileKey(old_tile.header.key));
  ASSERT_TRUE((*store)->Apply(damage).ok());
  {
    auto snapshot = (*store)->Snapshot();
    EXPECT_FALSE(testing::CheckBatches(*snapshot, layout).ok());
  }
  WriteBatch stale;
  stale.Put(Db::kTiles, EncodeTileKey(old_tile.header.key), EncodePointTile(old_tile).value());
  ASSERT_TRUE((*store)->Apply(stale).ok());
  auto snapshot = (*store)->Snapshot();
  EXPECT_FALSE(testing::CheckBatches(*snapshot, layout).ok());
}

TEST(CrashSafety, SigkilledWriterLeavesExactlyTheWholeCommittedBatches) {
  constexpr int kKills = 60;
  const BatchLayout layout;
  TempDir dir;
  const std::string path = dir.Sub("a");
  {
    auto store = OpenArchive(path, {.create = true, .initial_map_bytes = kSmallMap});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    WriteBatch scan;
    PutScan(scan, testing::BatchScan(layout));
    ASSERT_TRUE((*store)->Apply(scan).ok());
  }
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("random seed " + std::to_string(seed));
  std::mt19937 random(seed);
  std::uniform_int_distribution<int> delay_ms(5, 80);

  const auto start = std::chrono::steady_clock::now();
  std::uint64_t committed = 0, reported = 0;
  int kills = 0, kills_after_progress = 0;
  for (int round = 0; round < kKills; ++round) {
    SCOPED_TRACE("kill " + std::to_string(round));
    ASSERT_EQ(testing::ThreadCount(), 1) << "fork() needs a single-threaded test process";
    const bool use_writer = round % 2 == 0;
    Pipe commits;
    ChildProcess child([&] {
      commits.CloseRead();
      return WriteBatchesUntilKilled(path, layout, use_writer, commits);
    });
    commits.CloseWrite();
    // The kill must interrupt a writer at work, not one still opening the archive: on a loaded
    // machine a child can take longer than any fixed delay to start, so wait for its first
    // commit of this round (10 s at most), then kill it at a random moment after.
    std::string ids;
    if (commits.Readable(10000)) {
      char first[8];
      if (commits.ReadExactly(first, 8)) ids.assign(first, 8);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(random)));
    child.Kill(SIGKILL);
    ASSERT_EQ(child.Wait(), 128 + SIGKILL) << "the writer child failed before it was killed";
    ++kills;
    // Every batch the child saw committed before it died.
    ids += commits.ReadAll();
    ASSERT_EQ(ids.size() % 8, 0u);
    for (std::size_t i = 0; i < ids.size(); i += 8) {
      std::uint64_t id = 0;
      std::memcpy(&id, ids.data() + i, 8);
      reported = std::max(reported, id + 1);
    }

    auto store = OpenArchive(path, {});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    auto snapshot = (*store)->Snapshot();
    ASSERT_TRUE(snapshot.ok()) << snapshot.status().ToString();
    const testing::BatchCheck check = testing::CheckBatches(*snapshot, layout);
    ASSERT_TRUE(check.ok()) << check.Describe();
    ASSERT_GE(check.committed, reported) << "a batch reported committed is missing";
    ASSERT_GE(check.committed, committed) << "committed batches disappeared";
    if (check.committed > committed) ++kills_after_progress;
    committed = check.committed;
    const auto report = VerifyArchive(**store);
    ASSERT_TRUE(report.ok()) << report.status().ToString();
    EXPECT_TRUE(report->ok()) << (report->tile_problems.empty()
                                      ? report->meta_problems.front()
                                      : DescribeTileKey(report->tile_problems.front().key) + ": " +
                                            report->tile_problems.front().problem);
    EXPECT_EQ(report->tiles_checked, check.tiles);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ crash    ] %d kills in %.2f s; %llu batches committed, %d kills after progress\n",
              kills, seconds, static_cast<unsigned long long>(committed), kills_after_progress);
  EXPECT_EQ(kills, kKills);
  // The kills must have interrupted a writer at work, not one still opening the archive.
  EXPECT_GE(kills_after_progress, kKills / 2);
  EXPECT_GT(committed, static_cast<std::uint64_t>(kKills));
}

// Rewrites the same 64 tiles (4 KiB of noise each) in one transaction; returns the bytes written.
std::uint64_t RewriteTiles(TileStore& store, int round) {
  std::mt19937_64 noise(static_cast<std::uint64_t>(round));
  WriteBatch batch;
  std::uint64_t bytes = 0;
  for (std::uint16_t col = 0; col < 64; ++col) {
    std::vector<std::uint8_t> value(4000);
    for (auto& byte : value)
      byte = static_cast<std::uint8_t>(noise());
    value[0] = static_cast<std::uint8_t>(round);
    bytes += value.size();
    batch.Put(Db::kTiles, EncodeTileKey({0, kPointsLayer, 0, col}), std::move(value));
  }
  EXPECT_TRUE(store.Apply(batch).ok());
  return bytes;
}

std::uint64_t FileBytes(const std::string& path) {
  return std::filesystem::file_size(std::filesystem::path(path) / "data.mdb");
}

// A reader process takes a snapshot and is SIGKILLed while holding it. `bystander`: another
// process keeps the archive open throughout (a server, say), so the next open does not own the
// lock file alone and must clear the dead slot with mdb_reader_check.
void KilledReaderSlotIsClearedAndSpaceReused(bool bystander) {
  TempDir dir;
  const std::string path = dir.Sub("a");
  constexpr int kRounds = 8;
  std::uint64_t round_bytes = 0;
  {
    auto store = TileStore::Open(path, {.create = true, .initial_map_bytes = 1u << 20});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    round_bytes = RewriteTiles(**store, 0);
  }
  ASSERT_EQ(testing::ThreadCount(), 1) << "fork() needs a single-threaded test process";
  Pipe ready, hold;
  std::optional<ChildProcess> other;
  if (bystander) {
    other.emplace([&] {
      ready.CloseRead();
      hold.CloseWrite();
      auto store = TileStore::Open(path, {.read_only = true});
      const char ok = store.ok() ? 'b' : 'x';
      ready.Write(&ok, 1);
      char ignored;
      (void)hold.ReadExactly(&ignored, 1);  // until the parent closes `hold`
      return store.ok() ? 0 : 3;
    });
    char answer = 0;
    ASSERT_TRUE(ready.ReadExactly(&answer, 1));
    ASSERT_EQ(answer, 'b');
  }
  ChildProcess reader([&] {
    ready.CloseRead();
    hold.CloseWrite();
    auto store = TileStore::Open(path, {.read_only = true});
    if (!store.ok()) return 3;
    auto snapshot = (*store)->Snapshot();
    if (!snapshot.ok()) return 4;
    const char ok = 'r';
    ready.Write(&ok, 1);
    char ignored;
    (void)hold.ReadExactly(&ignored, 1);  // holds the snapshot until killed
    return 0;
  });
  char answer = 0;
  ASSERT_TRUE(ready.ReadExactly(&answer, 1));
  ASSERT_EQ(answer, 'r');

  // While the reader lives, its snapshot pins the pages of the first version: rewrites grow the
  // file (the control that shows the measure below can fail).
  {
    auto store = TileStore::Open(path, {});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
    const std::uint64_t before = FileBytes(path);
    for (int round = 1; round <= kRounds; ++round)
      RewriteTiles(**store, round);
    EXPECT_GE(FileBytes(path) - before, (kRounds - 2) * round_bytes)
        << "a live reader's snapshot should have pinned the old pages";
  }
  reader.Kill(SIGKILL);
  ASSERT_EQ(reader.Wait(), 128 + SIGKILL);

  auto store = TileStore::Open(path, {});
  ASSERT_TRUE(store.ok()) << store.status().ToString();
  if (bystander) {
    EXPECT_GE((*store)->stale_readers_cleared(), 1);
  }
  const std::uint64_t before = FileBytes(path);
  for (int round = kRounds + 1; round <= 3 * kRounds; ++round)
    RewriteTiles(**store, round);
  const std::uint64_t growth = FileBytes(path) - before;
  std::printf(
      "[ stale    ] bystander %d: %d stale slots cleared; file grew %llu bytes over %d "
      "rewrites of %llu bytes\n",
      bystander ? 1 : 0, (*store)->stale_readers_cleared(), static_cast<unsigned long long>(growth),
      2 * kRounds, static_cast<unsigned long long>(round_bytes));
  EXPECT_LE(growth, 3 * round_bytes)
      << "freed pages are not reused: a stale reader still pins them";
  auto snapshot = (*store)->Snapshot();
  ASSERT_TRUE(snapshot.ok());
  const auto value = snapshot->Get(Db::kTiles, EncodeTileKey({0, kPointsLayer, 0, 5}));
  ASSERT_TRUE(value.ok() && value->has_value());
  EXPECT_EQ((**value)[0], 3 * kRounds);

  if (other) {
    hold.CloseWrite();
    EXPECT_EQ(other->Wait(), 0);
  }
}

TEST(CrashSafety, KilledReaderSlotIsClearedOnOpenWhileAnotherProcessHoldsTheArchive) {
  KilledReaderSlotIsClearedAndSpaceReused(/*bystander=*/true);
}

TEST(CrashSafety, KilledLastReaderNoLongerPinsSpaceAfterReopen) {
  KilledReaderSlotIsClearedAndSpaceReused(/*bystander=*/false);
}

}  // namespace
}  // namespace asbuilt
