// Tile store benchmark (issue 3): for archives of the same simulated scan ingested with
// different tile sizes, measures
//   - bytes per point and compression ratio of the points layer;
//   - sequential read of decoded tiles (LMDB cursor + checksum + Zstd + Cap'n Proto + columns)
//     against the baseline of Zstd-decoding the same frames from memory, in the same run;
//   - random read latency, cold (LMDB get + decode) and warm (TileCache hit), p50 and p99;
//   - write throughput (encode + single-writer commits into a fresh archive);
//   - for the first archive, bytes per point and encode/decode rates of every column coding at
//     Zstd levels 1, 3, 6 and 9 (how the default coding and level were chosen).
// Usage: asbuilt_bench_storage [--json OUT.json] ARCHIVE...   (tools/bench prepares the archives)
#include <zstd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "storage/archive_meta.hpp"
#include "storage/blob_codec.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_cache.hpp"
#include "storage/tile_store.hpp"
#include "storage/tile_writer.hpp"

namespace {

using namespace asbuilt;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

struct CachedPoints : CachedTile {
  PointTile tile;
  std::size_t MemoryBytes() const override { return tile.MemoryBytes(); }
};

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<std::size_t>(p * values.size()))];
}

void Die(const Status& status) {
  std::fprintf(stderr, "asbuilt_bench_storage: %s\n", status.ToString().c_str());
  std::exit(1);
}

template <typename T>
T Check(Result<T> result) {
  if (!result.ok()) Die(result.status());
  return std::move(result).value();
}

nlohmann::json BenchArchive(const std::string& path, bool coding_study) {
  auto store = Check(OpenArchive(path, {.read_only = true}));
  auto snapshot = Check(store->Snapshot());
  const auto scans = Check(ReadScans(snapshot));
  std::uint64_t points = 0;
  for (const ScanInfo& scan : scans)
    points += scan.stats.points;
  const std::uint32_t tile_size = scans.empty() ? 0 : scans[0].tile_size;

  std::vector<TileKey> keys;
  std::vector<std::vector<std::uint8_t>> blobs;
  std::uint64_t stored = 0, raw = 0;
  if (Status s = snapshot.ForEach(Db::kTiles, {},
                                  [&](auto key, auto value) {
                                    keys.push_back(*DecodeTileKey(key));
                                    blobs.emplace_back(value.begin(), value.end());
                                    stored += value.size();
                                    raw += *PeekBlobRawSize(value);
                                    return Status::Ok();
                                  });
      !s.ok())
    Die(s);

  // Baseline: Zstd-decode the same frames from memory (no checksum, no message parsing), and
  // the engine: LMDB cursor + full decode of every tile. Rounds alternate so that load from other
  // processes hits both alike; the best round of each counts.
  std::vector<std::uint8_t> out;
  ZSTD_DCtx* dctx = ZSTD_createDCtx();
  double baseline_s = 1e9, sequential_s = 1e9;
  std::uint64_t decoded_points = 0;
  for (int round = 0; round < 5; ++round) {
    auto start = Clock::now();
    for (const auto& blob : blobs) {
      out.resize(*PeekBlobRawSize(blob));
      ZSTD_decompressDCtx(dctx, out.data(), out.size(), blob.data() + kBlobHeaderSize,
                          blob.size() - kBlobHeaderSize);
    }
    baseline_s = std::min(baseline_s, Seconds(start));
    decoded_points = 0;
    start = Clock::now();
    auto read = Check(store->Snapshot());
    if (Status s = read.ForEach(Db::kTiles, {},
                                [&](auto, auto value) {
                                  auto tile = DecodePointTile(value);
                                  if (!tile.ok()) return tile.status();
                                  decoded_points += tile->size();
                                  return Status::Ok();
                                });
        !s.ok())
      Die(s);
    sequential_s = std::min(sequential_s, Seconds(start));
  }
  ZSTD_freeDCtx(dctx);

  // The same decode from in-memory blobs, and the checked frame decode alone (where time goes).
  double memory_decode_s = 1e9, frame_decode_s = 1e9;
  for (int round = 0; round < 3; ++round) {
    auto start = Clock::now();
    for (const auto& blob : blobs)
      (void)Check(DecodePointTile(blob));
    memory_decode_s = std::min(memory_decode_s, Seconds(start));
    std::vector<std::uint8_t> buffer;
    std::size_t size = 0;
    start = Clock::now();
    for (const auto& blob : blobs)
      if (Status st = DecodeBlobInto(blob, buffer, size); !st.ok()) Die(st);
    frame_decode_s = std::min(frame_decode_s, Seconds(start));
  }

  // Random reads: cold (LMDB get + decode; the file is in the page cache) and warm (cache hit).
  std::mt19937 rng(1);
  std::vector<double> cold_us, warm_us;
  TileCache cache(1ull << 30);
  for (int i = 0; i < 2000; ++i) {
    const TileKey& key = keys[rng() % keys.size()];
    auto start = Clock::now();
    auto read = Check(store->Snapshot());
    auto blob = Check(read.Get(Db::kTiles, EncodeTileKey(key)));
    auto tile = std::make_shared<CachedPoints>();
    tile->tile = Check(DecodePointTile(*blob));
    cold_us.push_back(Seconds(start) * 1e6);
    cache.Insert(key, tile, read.txn_id());
    start = Clock::now();
    TileHandle hit = cache.Find(key);
    warm_us.push_back(Seconds(start) * 1e6);
    if (!hit) Die(Status::Internal("cache lost a tile"));
  }

  // Writes: encode every decoded tile again and commit through the single writer.
  std::vector<PointTile> tiles;
  for (const auto& blob : blobs)
    tiles.push_back(Check(DecodePointTile(blob)));
  const std::string scratch = path + ".write-bench";
  std::filesystem::remove_all(scratch);
  double write_s = 0;
  {
    auto target = Check(TileStore::Open(scratch, {.create = true}));
    TileWriter writer(*target);
    const auto start = Clock::now();
    for (std::size_t i = 0; i < tiles.size(); i += 64) {
      WriteBatch batch;
      for (std::size_t j = i; j < std::min(tiles.size(), i + 64); ++j)
        batch.Put(Db::kTiles, EncodeTileKey(tiles[j].header.key), Check(EncodePointTile(tiles[j])));
      if (Status s = writer.Submit(std::move(batch)); !s.ok()) Die(s);
    }
    if (Status s = writer.Flush(); !s.ok()) Die(s);
    write_s = Seconds(start);
  }
  std::filesystem::remove_all(scratch);

  const double mb = static_cast<double>(raw) / 1e6;
  nlohmann::json row = {
      {"archive", path},
      {"tile_size", tile_size},
      {"tiles", keys.size()},
      {"points", points},
      {"bytes_per_point", static_cast<double>(stored) / static_cast<double>(points)},
      {"compression_ratio", static_cast<double>(raw) / static_cast<double>(stored)},
      {"mean_tile_bytes", static_cast<double>(stored) / static_cast<double>(keys.size())},
      {"zstd_decode_mb_s", mb / baseline_s},
      {"sequential_read_mb_s", mb / sequential_s},
      {"sequential_read_tiles_s", static_cast<double>(keys.size()) / sequential_s},
      {"sequential_read_points_s", static_cast<double>(decoded_points) / sequential_s},
      {"sequential_vs_zstd_ratio", baseline_s / sequential_s},
      {"memory_decode_mb_s", mb / memory_decode_s},
      {"checked_frame_decode_mb_s", mb / frame_decode_s},
      {"cold_read_p50_us", Percentile(cold_us, 0.5)},
      {"cold_read_p99_us", Percentile(cold_us, 0.99)},
      {"warm_read_p50_us", Percentile(warm_us, 0.5)},
      {"warm_read_p99_us", Percentile(warm_us, 0.99)},
      {"write_mb_s", mb / write_s},
      {"write_tiles_s", static_cast<double>(keys.size()) / write_s},
  };

  if (coding_study) {
    nlohmann::json study = nlohmann::json::array();
    for (ColumnCoding coding :
         {ColumnCoding::kRaw, ColumnCoding::kShuffle, ColumnCoding::kDeltaZigzagShuffle}) {
      for (int level : {1, 3, 6, 9}) {
        PointCodecOptions options;
        options.zstd_level = level;
        options.cell_coding = options.xyz_coding = options.intensity_coding = coding;
        std::uint64_t bytes = 0;
        std::vector<std::vector<std::uint8_t>> encoded;
        auto start = Clock::now();
        for (const PointTile& tile : tiles) {
          encoded.push_back(Check(EncodePointTile(tile, options)));
          bytes += encoded.back().size();
        }
        const double encode_s = Seconds(start);
        start = Clock::now();
        for (const auto& blob : encoded)
          (void)Check(DecodePointTile(blob));
        const double decode_s = Seconds(start);
        const char* names[] = {"raw", "shuffle", "delta_zigzag_shuffle"};
        study.push_back(
            {{"coding", names[static_cast<int>(coding)]},
             {"zstd_level", level},
             {"bytes_per_point", static_cast<double>(bytes) / static_cast<double>(points)},
             {"encode_mb_s", mb / encode_s},
             {"decode_mb_s", mb / decode_s}});
      }
    }
    row["coding_study"] = study;
  }
  return row;
}

}  // namespace

int main(int argc, char** argv) {
  std::string json_path;
  std::vector<std::string> archives;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--json" && i + 1 < argc)
      json_path = argv[++i];
    else
      archives.push_back(arg);
  }
  if (archives.empty()) {
    std::fprintf(stderr, "usage: asbuilt_bench_storage [--json OUT.json] ARCHIVE...\n");
    return 1;
  }
  nlohmann::json results = nlohmann::json::array();
  std::printf("%6s %8s %8s %6s %10s %10s %6s %9s %9s %9s %9s %9s\n", "tile", "tiles", "B/pt",
              "ratio", "zstd MB/s", "read MB/s", "r/z", "cold p50", "cold p99", "warm p50",
              "warm p99", "write MB/s");
  for (std::size_t i = 0; i < archives.size(); ++i) {
    const auto row = BenchArchive(archives[i], i == 0);
    results.push_back(row);
    std::printf("%6u %8zu %8.2f %6.2f %10.0f %10.0f %6.2f %9.1f %9.1f %9.2f %9.2f %9.0f\n",
                row["tile_size"].get<unsigned>(), row["tiles"].get<std::size_t>(),
                row["bytes_per_point"].get<double>(), row["compression_ratio"].get<double>(),
                row["zstd_decode_mb_s"].get<double>(), row["sequential_read_mb_s"].get<double>(),
                row["sequential_vs_zstd_ratio"].get<double>(),
                row["cold_read_p50_us"].get<double>(), row["cold_read_p99_us"].get<double>(),
                row["warm_read_p50_us"].get<double>(), row["warm_read_p99_us"].get<double>(),
                row["write_mb_s"].get<double>());
    std::printf("       decode from memory %.0f MB/s, checked frame decode %.0f MB/s\n",
                row["memory_decode_mb_s"].get<double>(),
                row["checked_frame_decode_mb_s"].get<double>());
    if (row.contains("coding_study"))
      for (const auto& c : row["coding_study"])
        std::printf("    coding %-22s zstd %d: %.2f B/pt, encode %.0f MB/s, decode %.0f MB/s\n",
                    c["coding"].get<std::string>().c_str(), c["zstd_level"].get<int>(),
                    c["bytes_per_point"].get<double>(), c["encode_mb_s"].get<double>(),
                    c["decode_mb_s"].get<double>());
  }
  if (!json_path.empty()) {
    std::FILE* out = std::fopen(json_path.c_str(), "w");
    if (!out) return 1;
    std::fprintf(out, "%s\n", results.dump(2).c_str());
    std::fclose(out);
  }
  return 0;
}
