#include "algorithms/detect.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "algorithms/detect_merge.hpp"
#include "algorithms/detect_strip.hpp"
#include "engine/run/first_error.hpp"
#include "index/tile_grid.hpp"
#include "storage/blob_codec.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {

Result<std::vector<std::uint32_t>> DetectLabels::Tile(std::uint32_t t) const {
  std::vector<std::uint32_t> labels(sizes_[t]);
  if (labels.empty()) return labels;
  std::vector<std::uint8_t> raw;
  const Status decoded = DecodeBlob(packed_[t], raw);
  if (!decoded.ok() || raw.size() != 4 * labels.size())
    return Status::Internal("the labels of tile " + std::to_string(t) +
                            " do not unpack: " + decoded.ToString());
  std::memcpy(labels.data(), raw.data(), raw.size());
  return labels;
}

void DetectLabels::Set(std::uint32_t t, std::span<const std::uint32_t> labels) {
  packed_bytes_ -= packed_[t].size();
  packed_[t].clear();
  sizes_[t] = static_cast<std::uint32_t>(labels.size());
  if (!labels.empty())
    packed_[t] = EncodeBlob(
        {reinterpret_cast<const std::uint8_t*>(labels.data()), 4 * labels.size()}, kTileZstdLevel);
  packed_[t].shrink_to_fit();
  packed_bytes_ += packed_[t].size();
}

namespace {

// Detection grows over the lattice (each cell's nearest point). A point stacked behind one
// (storage/point_tile.hpp) takes its cell's primitive when it lies on that primitive within
// the primitive's distance tolerance — a second return off the same surface, not the wall
// seen through a gap behind it.
Status LabelStackedPoints(SurfaceTiles& tiles, DetectResult& result) {
  for (std::uint32_t t = 0; t < result.labels.tile_count(); ++t) {
    ASBUILT_ASSIGN_OR_RETURN(std::vector<std::uint32_t> labels, result.labels.Tile(t));
    if (labels.empty()) continue;
    ASBUILT_ASSIGN_OR_RETURN(const auto tile, tiles.Tile(t));
    if (!tile) continue;
    std::uint32_t lattice_label = 0;
    bool changed = false;
    for (std::size_t i = 0; i < tile->size(); ++i) {
      if (i == 0 || tile->cells[i] != tile->cells[i - 1]) {
        lattice_label = labels[i];
        continue;
      }
      if (lattice_label == 0) continue;
      const DetectedPrimitive& prim = result.primitives[lattice_label - 1];
      if (std::abs(SignedDistance(prim.fit.primitive, tile->positions[i])) <=
          prim.distance_tolerance) {
        labels[i] = lattice_label;
        changed = true;
        ++result.stats.points_labelled;
      }
    }
    if (changed) result.labels.Set(t, labels);
  }
  return Status::Ok();
}

// kInvalidArgument when `budget` cannot hold the maps of a tile and its eight neighbours.
Status CheckBudget(const ScanInfo& scan, const DetectOptions& options, std::uint64_t budget) {
  const std::uint64_t tile_points = std::uint64_t{scan.tile_size} * scan.tile_size;
  const std::uint64_t needed = 9 * 8 * std::min(scan.stats.points, tile_points);
  if (needed > budget)
    return Status::InvalidArgument(
        "detection over scan " + std::to_string(scan.id) + " needs at least " +
        std::to_string((needed + (1 << 20) - 1) >> 20) +
        " MiB for the label maps of a tile and its eight neighbours (8 bytes a point, tiles of " +
        std::to_string(scan.tile_size) + "²) but is given " + std::to_string(budget >> 20) +
        " MiB: raise --memory");
  if (options.seed_stride == 0 || options.min_points == 0 || options.strip_points == 0)
    return Status::InvalidArgument(
        "seed stride, minimum region size and strip size must be positive");
  return Status::Ok();
}

// The strips of a scan: about strip_points points each, whole tile columns, from the scan's size
// alone (so the result does not depend on the threads that run them), each growing into
// strip_halo tile columns of its neighbours (across the azimuth seam where the grid wraps).
std::vector<StripRange> Strips(const ScanInfo& scan, const TileGrid& grid,
                               const DetectOptions& options) {
  const std::uint32_t cols = grid.tile_cols();
  const std::uint64_t wanted = std::max<std::uint64_t>(1, scan.stats.points / options.strip_points);
  const auto count = static_cast<std::uint32_t>(std::min<std::uint64_t>(wanted, cols));
  const std::uint32_t halo = std::min(options.strip_halo, cols);
  std::vector<StripRange> strips;
  for (std::uint32_t k = 0; k < count; ++k) {
    StripRange strip;
    strip.first_col = cols * k / count;
    strip.end_col = cols * (k + 1) / count;
    if (count > 1 && strip.end_col - strip.first_col + 2 * halo < cols) {
      if (grid.azimuth_wraps()) {
        strip.grow.wrap_cols = cols;
        strip.grow.first_col = (strip.first_col + cols - halo) % cols;
        strip.grow.end_col = strip.grow.first_col + (strip.end_col - strip.first_col) + 2 * halo;
      } else {
        strip.grow.first_col = strip.first_col - std::min(strip.first_col, halo);
        strip.grow.end_col = std::min(cols, strip.end_col + halo);
      }
    }
    strips.push_back(strip);
  }
  return strips;
}

// Merges the strips' pieces and finishes the result.
Result<DetectResult> Finish(SurfaceTiles& tiles, const DetectOptions& options,
                            std::span<const StripRange> ranges, std::vector<StripResult>& strips) {
  DetectResult result;
  DetectStats& s = result.stats;
  for (const StripResult& strip : strips) {
    const DetectStats& t = strip.stats;
    s.plane_seeds += t.plane_seeds;
    s.curved_seeds += t.curved_seeds;
    s.regions += t.regions;
    s.undone_planes += t.undone_planes;
    s.edge_on += t.edge_on;
    s.maps_peak_bytes += t.maps_peak_bytes;
    s.maps_packs += t.maps_packs;
    s.tiles_decoded += t.tiles_decoded;
  }
  ASBUILT_RETURN_IF_ERROR(MergeStrips(options, ranges, tiles.grid().tile_cols(), strips, result));
  if (tiles.scan().stats.stacked > 0) ASBUILT_RETURN_IF_ERROR(LabelStackedPoints(tiles, result));
  s.points = tiles.scan().stats.points;
  return result;
}

}  // namespace

Result<DetectResult> DetectPrimitives(SurfaceTiles& tiles, const DetectOptions& options,
                                      std::uint64_t label_budget_bytes, ProgressReporter* progress,
                                      const std::atomic<bool>* cancel) {
  ASBUILT_RETURN_IF_ERROR(CheckBudget(tiles.scan(), options, label_budget_bytes));
  std::vector<StripResult> strips;
  const std::vector<StripRange> ranges = Strips(tiles.scan(), tiles.grid(), options);
  for (const StripRange& strip : ranges) {
    ASBUILT_ASSIGN_OR_RETURN(
        StripResult done, DetectStrip(tiles, options, strip, label_budget_bytes, progress, cancel));
    strips.push_back(std::move(done));
  }
  ASBUILT_ASSIGN_OR_RETURN(DetectResult result, Finish(tiles, options, ranges, strips));
  result.stats.tiles_decoded = tiles.tiles_decoded();
  return result;
}

Result<DetectResult> DetectPrimitives(const TileStore& store, const ScanInfo& scan,
                                      const DetectOptions& options, const DetectMemory& memory,
                                      int threads, ProgressReporter* progress,
                                      const std::atomic<bool>* cancel) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  const std::vector<StripRange> ranges = Strips(scan, grid, options);
  // Each strip running at once has its share of the budgets.
  const std::size_t running =
      std::max<std::size_t>(1, std::min<std::size_t>(ranges.size(), std::max(threads, 1)));
  const std::uint64_t maps_budget = memory.maps_bytes / running;
  ASBUILT_RETURN_IF_ERROR(CheckBudget(scan, options, maps_budget));
  std::vector<StripResult> strips(ranges.size());
  std::vector<std::uint64_t> decoded(ranges.size(), 0);
  FirstError first;
  tbb::task_arena arena(static_cast<int>(running));
  arena.execute([&] {
    tbb::parallel_for(
        std::size_t{0}, ranges.size(),
        [&](std::size_t k) {
          if (first.failed()) return;
          auto strip_tiles = SurfaceTiles::Open(store, scan, memory.cache_bytes / running);
          if (!strip_tiles.ok()) return first.Set(strip_tiles.status());
          auto done = DetectStrip(**strip_tiles, options, ranges[k], maps_budget, progress, cancel);
          if (!done.ok()) return first.Set(done.status());
          decoded[k] = (*strip_tiles)->tiles_decoded();
          strips[k] = std::move(done).value();
        },
        tbb::simple_partitioner());
  });
  ASBUILT_RETURN_IF_ERROR(first.status());
#if defined(__GLIBC__)
  // The strips' caches and maps are freed, but glibc keeps freed heap in its arenas (one per
  // thread that allocated): handed back, so the merge's reader below does not add to it.
  malloc_trim(0);
#endif
  // The strips' readers are gone: the merge's (stacked points) has the whole cache.
  ASBUILT_ASSIGN_OR_RETURN(auto tiles, SurfaceTiles::Open(store, scan, memory.cache_bytes));
  ASBUILT_ASSIGN_OR_RETURN(DetectResult result, Finish(*tiles, options, ranges, strips));
  for (std::uint64_t d : decoded)
    result.stats.tiles_decoded += d;
  result.stats.tiles_decoded += tiles->tiles_decoded();
  return result;
}

}  // namespace asbuilt
