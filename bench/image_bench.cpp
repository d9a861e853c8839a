// asbuilt_bench_image ARCHIVE [--scan ID] [--size WxH] [--threads N]: time and peak RSS of the
// reflectance image of a scan (default 8192 × 4096, the paper's Mercator image, seed 000 §3.1)
// against reading and decoding the same tiles alone, in the same run.
//
// Each phase runs in a forked child so its peak RSS (wait4's ru_maxrss) is its own; the child
// reports its wall time through a pipe. Prints one JSON line per phase and one with the ratio.
// Make a large scan first, e.g.
//   asbuilt simulate --scene pipe-rack --stations 1 --grid 8192x4096 -o - | asbuilt ingest big -
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "bench/child_phase.hpp"
#include "engine/imaging/image_render.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"

namespace {

using namespace asbuilt;

using bench::Phase;
using bench::RunChild;

// The baseline: every point tile of the scan read from LMDB and decoded, a tile row at a time
// with the rows' tiles decoded in parallel, as the renderer reads them; returns the points.
long long DecodeAll(const std::string& archive, const ScanInfo& scan, unsigned threads) {
  auto store = OpenArchive(archive, {.read_only = true});
  if (!store.ok()) return -1;
  auto grid = TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps);
  auto snapshot = (*store)->Snapshot();
  if (!grid.ok() || !snapshot.ok()) return -1;
  std::atomic<long long> points{0};
  std::atomic<bool> failed{false};
  oneapi::tbb::task_arena arena(static_cast<int>(threads));
  for (std::uint16_t row = 0; row < grid->tile_rows(); ++row) {
    std::vector<std::optional<std::span<const std::uint8_t>>> blobs(grid->tile_cols());
    for (std::uint16_t col = 0; col < grid->tile_cols(); ++col) {
      auto blob = snapshot->Get(Db::kTiles, EncodeTileKey({scan.id, kPointsLayer, row, col}));
      if (!blob.ok()) return -1;
      blobs[col] = *blob;
    }
    arena.execute([&] {
      oneapi::tbb::parallel_for(std::size_t{0}, blobs.size(), [&](std::size_t i) {
        if (!blobs[i]) return;
        auto tile = DecodePointTile(*blobs[i]);
        if (!tile.ok())
          failed = true;
        else
          points += static_cast<long long>(tile->size());
      });
    });
  }
  return failed ? -1 : points.load();
}

long long Render(const std::string& archive, const ScanInfo& scan, ImageSize size, unsigned threads,
                 const std::string& output) {
  auto store = OpenArchive(archive, {.read_only = true});
  if (!store.ok()) return -1;
  ImageOptions options;
  options.size = size;
  options.output = output;
  options.threads = threads;
  options.memory_bytes = 256ull << 20;
  auto summary = RenderImage(**store, scan, options, nullptr);
  std::remove(output.c_str());
  if (!summary.ok()) {
    std::fprintf(stderr, "render: %s\n", summary.status().ToString().c_str());
    return -1;
  }
  return static_cast<long long>(size.width) * size.height;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s ARCHIVE [--scan ID] [--size WxH] [--threads N]\n", argv[0]);
    return 1;
  }
  const std::string archive = argv[1];
  std::string scan_id = "0";
  ImageSize size{8192, 4096};
  unsigned threads = 2;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i], value = argv[i + 1];
    if (flag == "--scan") {
      scan_id = value;
    } else if (flag == "--size") {
      auto parsed = ParseImageSize(value);
      if (!parsed.ok()) {
        std::fprintf(stderr, "%s\n", parsed.status().ToString().c_str());
        return 1;
      }
      size = *parsed;
    } else if (flag == "--threads") {
      threads = static_cast<unsigned>(std::max(1, std::atoi(value.c_str())));
    } else {
      std::fprintf(stderr, "unknown option %s\n", flag.c_str());
      return 1;
    }
  }
  ScanInfo scan;
  {
    // Closed again before forking: LMDB environments must not cross fork().
    auto store = OpenArchive(archive, {.read_only = true});
    if (!store.ok()) {
      std::fprintf(stderr, "%s\n", store.status().ToString().c_str());
      return 1;
    }
    auto scans = ReadScans(**store);
    if (!scans.ok()) return 1;
    auto found = FindScan(*scans, scan_id);
    if (!found.ok()) {
      std::fprintf(stderr, "%s\n", found.status().ToString().c_str());
      return 1;
    }
    scan = *found;
  }
  std::printf(
      "{\"bench\":\"image\",\"scan\":%u,\"grid\":[%u,%u],\"tile\":%u,\"points\":%llu,"
      "\"threads\":%u}\n",
      scan.id, scan.columns, scan.rows, scan.tile_size,
      static_cast<unsigned long long>(scan.stats.points), threads);
  const Phase decode = RunChild([&] { return DecodeAll(archive, scan, threads); });
  const std::string output = "/tmp/asbuilt_bench_image_" + std::to_string(getpid()) + ".png";
  const Phase render = RunChild([&] { return Render(archive, scan, size, threads, output); });
  if (decode.items < 0 || render.items < 0) {
    std::fprintf(stderr, "a phase failed\n");
    return 1;
  }
  std::printf(
      "{\"phase\":\"decode tiles\",\"seconds\":%.3f,\"points\":%llu,\"Mpoints_per_s\":%.2f,"
      "\"peak_rss_mib\":%.1f}\n",
      decode.seconds, static_cast<unsigned long long>(decode.items),
      static_cast<double>(decode.items) / decode.seconds / 1e6,
      static_cast<double>(decode.peak_rss_kib) / 1024);
  std::printf(
      "{\"phase\":\"reflectance image\",\"size\":[%u,%u],\"seconds\":%.3f,"
      "\"Mpixels_per_s\":%.2f,\"peak_rss_mib\":%.1f}\n",
      size.width, size.height, render.seconds,
      static_cast<double>(render.items) / render.seconds / 1e6,
      static_cast<double>(render.peak_rss_kib) / 1024);
  std::printf("{\"ratio_time\":%.2f,\"ratio_peak_rss\":%.2f}\n", render.seconds / decode.seconds,
              static_cast<double>(render.peak_rss_kib) / static_cast<double>(decode.peak_rss_kib));
  return 0;
}
