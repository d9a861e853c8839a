// The server under concurrent writers and dying clients: 8 clients stream tiles while an ingest
// writes into the same archive, and a client killed in the middle of a stream leaves nothing
// held (calls, snapshots, buffers) while the server goes on serving.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <map>
#include <mutex>
#include <numbers>
#include <random>
#include <set>
#include <thread>

#include "engine/api/client.hpp"
#include "engine/ingest/ingest.hpp"
#include "index/tile_grid.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"
#include "tests/engine/api/api_fixture.hpp"
#include "tests/support/ptx_fixture.hpp"

namespace asbuilt {
namespace {

using testing::ServerProcess;
using testing::TempDir;

std::uint64_t Fnv1a(const std::uint8_t* bytes, std::size_t size) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < size; ++i)
    h = (h ^ bytes[i]) * 1099511628211ull;
  return h ^ size;
}

IngestOptions IngestOf(const std::string& archive, const std::string& file) {
  IngestOptions options;
  options.archive = archive;
  options.files = {file};
  options.tile_size = 16;
  options.threads = 1;
  options.progress = ProgressMode::kNone;
  return options;
}

std::vector<testing::PtxScanSpec> Scans(std::uint32_t count, std::uint32_t seed) {
  std::vector<testing::PtxScanSpec> scans;
  for (std::uint32_t i = 0; i < count; ++i) {
    testing::PtxScanSpec spec;
    spec.columns = 192;
    spec.rows = 96;
    spec.seed = seed + i;
    scans.push_back(spec);
  }
  return scans;
}

// One tiles() call as a client saw it.
struct Received {
  std::uint32_t scan = 0;
  std::uint64_t snapshot = 0;
  std::map<std::pair<std::uint16_t, std::uint16_t>, std::uint64_t> tiles;  // (row, col) → hash
};

TEST(ApiConcurrency, EightClientsReadConsistentTilesWhileAnIngestWrites) {
  TempDir dir;
  const std::string archive = dir.Sub("archive");
  testing::WritePtxFile(dir.Sub("first.ptx"), Scans(1, 100));
  testing::WritePtxFile(dir.Sub("more.ptx"), Scans(7, 200));
  ASSERT_TRUE(Ingest(IngestOf(archive, dir.Sub("first.ptx")), nullptr).ok());
  auto server = testing::StartTestServer(archive, {}, dir.Sub("server.err"));

  std::atomic<bool> ingested{false};
  Status ingest_status;
  std::thread writer([&] {
    ingest_status = Ingest(IngestOf(archive, dir.Sub("more.ptx")), nullptr).status();
    ingested.store(true);
  });
  std::mutex mutex;
  std::vector<Received> received;
  std::vector<std::string> problems;
  std::atomic<std::uint64_t> rounds_during_ingest{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < 8; ++r) {
    readers.emplace_back([&, r] {
      try {
        client::Client c(server->address());
        std::uint64_t last_snapshot = 0;
        for (int rounds_after = 0; rounds_after < 2;) {
          const bool writing = !ingested.load();
          const client::ScanList list = c.Scans();
          for (const client::ScanInfo& scan : list.scans) {
            client::TileQuery query;
            query.scan = std::to_string(scan.id);
            query.form = client::TileForm::kRaw;
            Received got;
            got.scan = scan.id;
            const auto summary = c.Tiles(query, [&](client::Tile&& tile) {
              const auto decoded = DecodePointTile(tile.raw);
              const TileKey key{tile.key.scan, tile.key.layer, tile.key.row, tile.key.col};
              std::lock_guard lock(mutex);
              if (!decoded.ok())
                problems.push_back("reader " + std::to_string(r) + ": " + DescribeTileKey(key) +
                                   ": " + decoded.status().ToString());
              else if (decoded->header.key != key)
                problems.push_back("reader " + std::to_string(r) + ": " + DescribeTileKey(key) +
                                   " holds another tile");
              got.tiles[{tile.key.row, tile.key.col}] = Fnv1a(tile.raw.data(), tile.raw.size());
            });
            got.snapshot = summary.snapshot;
            std::lock_guard lock(mutex);
            if (summary.snapshot < last_snapshot)
              problems.push_back("reader " + std::to_string(r) + ": snapshot went back");
            last_snapshot = summary.snapshot;
            received.push_back(std::move(got));
          }
          if (writing) rounds_during_ingest.fetch_add(1);
          if (!writing) ++rounds_after;
        }
      } catch (const std::exception& e) {
        std::lock_guard lock(mutex);
        problems.push_back("reader " + std::to_string(r) + ": " + e.what());
      }
    });
  }
  writer.join();
  for (std::thread& t : readers)
    t.join();
  ASSERT_TRUE(ingest_status.ok()) << ingest_status.ToString();
  for (const std::string& problem : problems)
    ADD_FAILURE() << problem;
  EXPECT_GT(rounds_during_ingest.load(), 0u) << "no client read while the ingest wrote";

  // Every received tile is the committed tile of the final archive, and every scan a client saw
  // was whole (a scan's record is committed after its tiles).
  StoreOptions read_only;
  read_only.read_only = true;
  auto store = OpenArchive(archive, read_only).value();
  const ReadSnapshot snapshot = store->Snapshot().value();
  const std::vector<ScanInfo> scans = ReadScans(snapshot).value();
  ASSERT_EQ(scans.size(), 8u);
  std::map<std::uint32_t, std::map<std::pair<std::uint16_t, std::uint16_t>, std::uint64_t>> final;
  for (const ScanInfo& scan : scans) {
    const TileGrid grid =
        TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps).value();
    for (std::uint16_t row = 0; row < grid.tile_rows(); ++row)
      for (std::uint16_t col = 0; col < grid.tile_cols(); ++col) {
        const auto blob =
            snapshot.Get(Db::kTiles, EncodeTileKey({scan.id, kPointsLayer, row, col})).value();
        if (blob) final[scan.id][{row, col}] = Fnv1a(blob->data(), blob->size());
      }
  }
  std::set<std::uint32_t> seen_scans;
  for (const Received& got : received) {
    seen_scans.insert(got.scan);
    EXPECT_EQ(got.tiles, final[got.scan]) << "scan " << got.scan << " at snapshot " << got.snapshot;
  }
  EXPECT_EQ(seen_scans.size(), 8u);
  EXPECT_GT(received.size(), 8u * 8u);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

// One scan of tile_rows × tile_cols full 64² tiles written straight into a new archive: a
// stream of it (about 19 bytes a point decoded) is far larger than any socket buffer.
void WriteLargeScan(const std::string& archive, std::uint16_t tile_rows, std::uint16_t tile_cols) {
  StoreOptions options;
  options.create = true;
  auto store = OpenArchive(archive, options).value();
  constexpr std::uint32_t kTile = 64;
  ScanInfo scan;
  scan.id = 0;
  scan.name = "large";
  scan.columns = tile_cols * kTile;
  scan.rows = tile_rows * kTile;
  scan.tile_size = kTile;
  scan.azimuth_wraps = true;
  scan.azimuth_step = 2 * std::numbers::pi / scan.columns;
  scan.azimuth_start = -std::numbers::pi + scan.azimuth_step / 2;
  scan.zenith_step = 2.9 / scan.rows;
  scan.zenith_start = 0.1;
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::int64_t> coordinate(-100000, 100000);
  WriteBatch batch;
  for (std::uint16_t row = 0; row < tile_rows; ++row)
    for (std::uint16_t col = 0; col < tile_cols; ++col) {
      PointTile tile;
      tile.header = {{0, kPointsLayer, row, col}, kTile, kTile};
      for (std::uint32_t cell = 0; cell < kTile * kTile; ++cell) {
        const std::int64_t q[3] = {coordinate(rng), coordinate(rng), coordinate(rng)};
        ASSERT_TRUE(AppendPoint(tile, q, cell, static_cast<std::uint16_t>(rng()), nullptr).ok());
      }
      scan.stats.points += tile.size();
      batch.Put(Db::kTiles, EncodeTileKey(tile.header.key), EncodePointTile(tile).value());
    }
  PutScan(batch, scan);
  ASSERT_TRUE(store->Apply(batch).ok());
}

client::ServerStats WaitForStats(client::Client& c,
                                 const std::function<bool(const client::ServerStats&)>& done) {
  client::ServerStats stats = c.Stats();
  for (int i = 0; i < 200 && !done(stats); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stats = c.Stats();
  }
  return stats;
}

TEST(ApiConcurrency, AClientKilledMidStreamLeavesNothingHeldAndTheServerServesOn) {
  TempDir dir;
  const std::string archive = dir.Sub("archive");
  WriteLargeScan(archive, 8, 20);  // 160 tiles, 655 360 points, about 12 MB decoded
  auto server = testing::StartTestServer(archive, {}, dir.Sub("server.err"));
  client::Client observer(server->address());
  const client::ServerStats baseline = observer.Stats();
  EXPECT_EQ(baseline.readers, 0u);
  EXPECT_EQ(baseline.calls_in_flight, 0u);
  std::uint64_t resident_first = 0;
  for (int round = 0; round < 3; ++round) {
    SCOPED_TRACE("round " + std::to_string(round));
    auto slow = std::make_unique<ServerProcess>(
        std::vector<std::string>{ASBUILT_API_TEST_CLIENT, server->address(), "0", "40"},
        dir.Sub("client.err"), 30, "streaming ");
    // The stream is under way and held back by the slow client: its call, its snapshot and
    // its queued chunks are on the server.
    const client::ServerStats during = WaitForStats(observer, [](const client::ServerStats& s) {
      return s.readers == 1 && s.buffered_bytes > 0;
    });
    EXPECT_EQ(during.calls_in_flight, 1u);
    EXPECT_EQ(during.readers, 1u);
    EXPECT_GT(during.buffered_bytes, 0u);
    EXPECT_EQ(slow->Stop(SIGKILL), 128 + SIGKILL);
    const client::ServerStats after = WaitForStats(observer, [](const client::ServerStats& s) {
      return s.readers == 0 && s.calls_in_flight == 0 && s.buffered_bytes == 0 &&
             s.connections == 1;
    });
    EXPECT_EQ(after.readers, baseline.readers);
    EXPECT_EQ(after.calls_in_flight, 0u);
    EXPECT_EQ(after.buffered_bytes, 0u);
    EXPECT_EQ(after.connections, 1u);  // the observer
    EXPECT_TRUE(server->Running());
    if (round == 0) resident_first = after.resident_bytes;
    if (round == 2) {  // no growth from round to round: what a killed stream held was freed
      EXPECT_LT(after.resident_bytes, resident_first + (48u << 20));
    }
  }
  // The whole stream still arrives for a client that stays.
  client::TileQuery all;
  all.scan = "0";
  std::uint64_t points = 0;
  const auto summary = observer.Tiles(all, [&](client::Tile&& t) { points += t.points->x.size(); });
  EXPECT_EQ(summary.tiles, 160u);
  EXPECT_EQ(points, 160u * 64 * 64);
  EXPECT_EQ(server->Stop(SIGTERM), 0) << server->Stderr();
}

}  // namespace
}  // namespace asbuilt
