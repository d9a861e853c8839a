// Readers in another process: a reader process and reader threads read while this process's
// writer commits and grows the map; each snapshot shows exactly one committed version.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "storage/point_tile.hpp"
#include "storage/tile_store.hpp"
#include "storage/tile_writer.hpp"
#include "tests/support/child_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::ChildProcess;
using testing::Pipe;
using testing::TempDir;

constexpr int kTiles = 16;
constexpr std::uint64_t kInitialMap = 1u << 20;

std::uint64_t Noise(std::uint64_t x) {
  x = (x ^ (x >> 33)) * 0xff51afd7ed558ccdull;
  x = (x ^ (x >> 33)) * 0xc4ceb9fe1a85ec53ull;
  return x ^ (x >> 33);
}

// Tile t of version v: 1 + (v * 37) % 1024 points whose x all equal v, y noise derived from
// (v, t, i). A mix of versions, a torn value or a stale page would break one of these.
PointTile VersionTile(int v, int t) {
  PointTile tile;
  tile.header = {{0, 0, 0, static_cast<std::uint16_t>(t)}, 32, 32};
  const int points = 1 + (v * 37) % 1024;
  for (int i = 0; i < points; ++i) {
    tile.cells.push_back(static_cast<std::uint32_t>(i));
    tile.x.push_back(v);
    tile.y.push_back(
        static_cast<std::int32_t>(Noise((std::uint64_t(v) << 32) ^ (t << 16) ^ i) & 0xffffff));
    tile.z.push_back(t);
    tile.intensity.push_back(static_cast<std::uint16_t>(i));
    tile.flags.push_back(0);
  }
  return tile;
}

// The version all tiles of one snapshot carry: -1 when the snapshot holds none of them yet,
// -2 (and `error` set) when a tile does not decode, is not a version tile, or the snapshot mixes
// versions or holds only some tiles.
int SnapshotVersion(const ReadSnapshot& snapshot, std::string& error) {
  int version = -1, present = 0;
  for (int t = 0; t < kTiles; ++t) {
    const auto value =
        snapshot.Get(Db::kTiles, EncodeTileKey({0, 0, 0, static_cast<std::uint16_t>(t)}));
    if (!value.ok()) {
      error = value.status().ToString();
      return -2;
    }
    if (!value->has_value()) continue;
    ++present;
    const auto tile = DecodePointTile(**value);
    if (!tile.ok() || tile->x.empty()) {
      error = "tile " + std::to_string(t) + ": " + tile.status().ToString();
      return -2;
    }
    const int v = tile->x[0];
    const PointTile expected = VersionTile(v, t);
    if (tile->cells != expected.cells || tile->x != expected.x || tile->y != expected.y ||
        tile->z != expected.z) {
      error = "tile " + std::to_string(t) + " is not version " + std::to_string(v) + " exactly";
      return -2;
    }
    if (version >= 0 && v != version) {
      error =
          "one snapshot holds versions " + std::to_string(version) + " and " + std::to_string(v);
      return -2;
    }
    version = v;
  }
  if (present != 0 && present != kTiles) {
    error = "one snapshot holds " + std::to_string(present) + " of " + std::to_string(kTiles) +
            " tiles";
    return -2;
  }
  return version;
}

struct ReaderReport {
  std::uint64_t snapshots = 0;
  std::uint64_t versions_seen = 0;  // distinct versions, in increasing order
  std::uint64_t map_bytes = 0;      // the reader process's map when it stopped
  char error[256] = {};
};

// Child: reads snapshots until `stop` is closed; writes -1 to `progress` once open, then each newer
// version it sees (int32), and its ReaderReport to `result` at the end. Versions never go back.
int ReadUntilStopped(const std::string& path, Pipe& stop, Pipe& progress, Pipe& result) {
  ReaderReport report;
  auto fail = [&](const std::string& what) {
    std::snprintf(report.error, sizeof report.error, "%s", what.c_str());
    result.Write(&report, sizeof report);
    return 3;
  };
  auto store = TileStore::Open(path, {.read_only = true});
  if (!store.ok()) return fail(store.status().ToString());
  std::int32_t last = -1;
  progress.Write(&last, sizeof last);
  while (!stop.Readable(0)) {
    auto snapshot = (*store)->Snapshot();
    if (!snapshot.ok()) return fail("snapshot: " + snapshot.status().ToString());
    std::string error;
    const std::int32_t version = SnapshotVersion(*snapshot, error);
    if (version == -2) return fail(error);
    if (version < last) return fail("version went back from " + std::to_string(last));
    if (version > last) {
      ++report.versions_seen;
      progress.Write(&version, sizeof version);
    }
    last = version;
    ++report.snapshots;
  }
  report.map_bytes = (*store)->map_bytes();
  result.Write(&report, sizeof report);
  return 0;
}

TEST(MultiProcess, ReaderProcessAndThreadsSeeOnlyWholeCommittedVersionsWhileMapGrows) {
  TempDir dir;
  const std::string path = dir.Sub("a");
  {
    auto store = TileStore::Open(path, {.create = true, .initial_map_bytes = kInitialMap});
    ASSERT_TRUE(store.ok()) << store.status().ToString();
  }
  // The reader process is forked before this process opens the archive or starts a thread.
  ASSERT_EQ(testing::ThreadCount(), 1) << "fork() needs a single-threaded test process";
  Pipe stop, progress, result;
  ChildProcess reader([&] {
    stop.CloseWrite();
    progress.CloseRead();
    result.CloseRead();
    return ReadUntilStopped(path, stop, progress, result);
  });
  stop.CloseRead();
  progress.CloseWrite();
  result.CloseWrite();
  std::int32_t process_version = 0;
  ASSERT_TRUE(progress.ReadExactly(&process_version, sizeof process_version))
      << "the reader process died before reading";
  ASSERT_EQ(process_version, -1);

  auto opened = TileStore::Open(path, {.initial_map_bytes = kInitialMap});
  ASSERT_TRUE(opened.ok()) << opened.status().ToString();
  TileStore& store = **opened;
  std::atomic<bool> done{false};
  std::atomic<long> thread_snapshots{0}, thread_failures{0};
  std::atomic<int> thread_versions{0};                   // distinct versions seen by reader 0
  std::atomic<int> thread_latest[4] = {-1, -1, -1, -1};  // the newest version each thread saw
  // Watchdog against a writer that makes no progress while the threads read: when no commit
  // happened for kStarvation, the threads stop reading (so the test ends) and report it.
  constexpr auto kStarvation = std::chrono::seconds(5);
  using Clock = std::chrono::steady_clock;
  std::atomic<Clock::rep> last_commit{Clock::now().time_since_epoch().count()};
  std::atomic<bool> starved{false};
  std::mutex error_mutex;
  std::string thread_error;
  std::vector<std::thread> readers;
  // Stops and joins the reader threads however the test body ends.
  struct Joiner {
    std::atomic<bool>& done;
    std::vector<std::thread>& threads;
    ~Joiner() {
      done = true;
      for (std::thread& thread : threads)
        if (thread.joinable()) thread.join();
    }
  } joiner{done, readers};
  for (int r = 0; r < 4; ++r)
    readers.emplace_back([&, r] {
      int last = -1;
      while (!done.load()) {
        if (Clock::now() - Clock::time_point(Clock::duration(last_commit.load())) > kStarvation) {
          starved = true;
          return;
        }
        std::string error;
        int version = -2;
        if (auto snapshot = store.Snapshot(); snapshot.ok())
          version = SnapshotVersion(*snapshot, error);
        else
          error = snapshot.status().ToString();
        if (version != -2 && version < last) error = "version went back", version = -2;
        if (version == -2) {
          ++thread_failures;
          std::lock_guard lock(error_mutex);
          thread_error = error;
          return;
        }
        if (r == 0 && version > last) ++thread_versions;
        last = version;
        thread_latest[r] = version;
        ++thread_snapshots;
      }
    });

  // Write versions until the map grew twice and both the reader process and the threads saw at
  // least 4 distinct ones (at least 30 versions, at most 2000), so that reads overlap commits and
  // growths. Each version also leaves 32 KiB in the ledger, so the data outgrows the map.
  int versions_written = 0, process_versions = 0;
  {
    TileWriter writer(store,
                      {.max_txn_bytes = 256u << 10, .max_txn_delay = std::chrono::milliseconds(1)});
    for (int v = 0; v < 2000; ++v) {
      while (progress.Readable(0) && progress.ReadExactly(&process_version, sizeof process_version))
        ++process_versions;
      if (v >= 30 && process_versions >= 4 && thread_versions.load() >= 4 &&
          store.map_growths() >= 2)
        break;
      if (thread_failures.load() > 0 || starved.load()) break;
      WriteBatch batch;
      for (int t = 0; t < kTiles; ++t)
        batch.Put(Db::kTiles, EncodeTileKey({0, 0, 0, static_cast<std::uint16_t>(t)}),
                  EncodePointTile(VersionTile(v, t), {.zstd_level = 1}).value());
      std::vector<std::uint8_t> bulk(32u << 10);
      for (std::size_t i = 0; i < bulk.size(); ++i)
        bulk[i] = static_cast<std::uint8_t>(Noise(std::uint64_t(v) * bulk.size() + i));
      batch.Put(Db::kLedger, "bulk/" + std::to_string(v), std::move(bulk));
      ASSERT_TRUE(writer
                      .Submit(std::move(batch),
                              [&] { last_commit = Clock::now().time_since_epoch().count(); })
                      .ok());
      ++versions_written;
      if (v % 8 == 7) {  // let the readers see intermediate versions
        ASSERT_TRUE(writer.Flush().ok());
      }
    }
    ASSERT_TRUE(writer.Flush().ok());
  }
  // Every reader must reach the final version before it is stopped (the reader process reads it
  // past its initial map, which makes it adopt the grown map).
  const int final_version = versions_written - 1;
  while (process_version != final_version &&
         progress.ReadExactly(&process_version, sizeof process_version))
    ++process_versions;
  EXPECT_EQ(process_version, final_version) << "the reader process stopped early";
  for (int r = 0; r < 4; ++r)
    while (thread_latest[r].load() != final_version && thread_failures.load() == 0 &&
           !starved.load())
      std::this_thread::yield();
  done = true;
  for (std::thread& thread : readers)
    thread.join();
  stop.CloseWrite();
  ReaderReport report;
  ASSERT_TRUE(result.ReadExactly(&report, sizeof report)) << "the reader process sent no report";
  EXPECT_EQ(reader.Wait(), 0) << report.error;
  EXPECT_EQ(report.error[0], '\0') << report.error;
  EXPECT_EQ(thread_failures.load(), 0) << thread_error;
  EXPECT_FALSE(starved.load())
      << "the writer made no progress for " << kStarvation.count()
      << " s while 4 reader threads took snapshots back to back: TileStore::Grow waits for the "
         "exclusive gate_ (std::shared_mutex, which lets new readers in while a writer waits) "
         "and is starved as long as some snapshot of this process is always open";

  std::printf(
      "[ readers  ] %d versions written, %llu map growths; process: %llu snapshots, "
      "%llu versions; threads: %ld snapshots\n",
      versions_written, static_cast<unsigned long long>(store.map_growths()),
      static_cast<unsigned long long>(report.snapshots),
      static_cast<unsigned long long>(report.versions_seen), thread_snapshots.load());
  EXPECT_GT(store.map_growths(), 0u) << "the map was meant to grow while readers read";
  // The reader process adopted the grown map (MDB_MAP_RESIZED handled by Snapshot()).
  EXPECT_GT(report.map_bytes, kInitialMap);
  EXPECT_GE(report.versions_seen, 4u);
  if (!starved.load()) {
    EXPECT_GE(thread_versions.load(), 4);
  }
}

}  // namespace
}  // namespace asbuilt
