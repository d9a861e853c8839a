#include "engine/scheduler.hpp"

#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>

#include "engine/tile_context.hpp"
#include "engine/visitor_ledger.hpp"
#include "index/tile_grid.hpp"
#include "storage/layer_tile.hpp"
#include "storage/mesh_tile.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {
namespace {

// Finished tiles handed to the writer at once (see write_stage).
constexpr std::uint64_t kTilesPerSubmit = 16;
constexpr std::uint64_t kBytesPerSubmit = 1u << 20;
constexpr std::chrono::microseconds kQuickArrival{2000};  // tiles closer than this are batched

// Keys of one scan's layer share this 6-byte prefix (scan:u32 | layer:u16).
std::vector<std::uint8_t> LayerPrefix(std::uint32_t scan, std::uint16_t layer) {
  const auto key = EncodeTileKey({scan, layer, 0, 0});
  return {key.begin(), key.begin() + 6};
}

// Tiles of (scan, layer) present in the store, as row-major tile indices.
Result<std::vector<bool>> PresentTiles(const ReadSnapshot& snapshot, std::uint32_t scan,
                                       std::uint16_t layer, const TileGrid& grid) {
  std::vector<bool> present(grid.tile_count(), false);
  ASBUILT_RETURN_IF_ERROR(
      snapshot.ForEach(Db::kTiles, LayerPrefix(scan, layer), [&](auto key_bytes, auto) {
        ASBUILT_ASSIGN_OR_RETURN(const TileKey key, DecodeTileKey(key_bytes));
        if (key.tile_row < grid.tile_rows() && key.tile_col < grid.tile_cols())
          present[std::size_t{key.tile_row} * grid.tile_cols() + key.tile_col] = true;
        return Status::Ok();
      }));
  return present;
}

struct OutputPlan {
  LayerInfo layer;
  bool is_new = false;
  bool restart = false;
  bool had_previous = false;  // an earlier record or earlier tiles existed
  VisitorJobRecord record;
};

// Resolves input and output layers, compares job records and, where a job starts over, deletes
// the layer's old tiles of the scan; then commits the catalogue entries and the records.
Status PrepareOutputs(TileStore& store, const ScanInfo& scan,
                      const std::vector<const Visitor*>& visitors, std::vector<OutputPlan>& plans,
                      std::vector<LayerInfo>& inputs) {
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> catalogue, ReadLayers(snapshot));
  std::map<std::string, LayerInfo> by_name;
  std::uint16_t next_id = kFirstCustomLayer;
  for (const LayerInfo& layer : catalogue) {
    by_name[layer.name] = layer;
    if (layer.id >= next_id) next_id = static_cast<std::uint16_t>(layer.id + 1);
  }
  std::set<std::string> input_names, output_names;
  for (const Visitor* visitor : visitors)
    for (const std::string& name : visitor->inputs())
      if (name != "points") input_names.insert(name);
  for (const std::string& name : input_names) {
    const auto found = by_name.find(name);
    if (found == by_name.end())
      return Status::NotFound("input layer '" + name + "' is not in the archive's catalogue");
    if (found->second.kind != LayerKind::kValues)
      return Status::InvalidArgument("input layer '" + name + "' is not a value layer");
    inputs.push_back(found->second);
  }
  WriteBatch head;
  for (const Visitor* visitor : visitors) {
    const std::string name = visitor->output();
    if (name.empty() || name == "points" || input_names.count(name) ||
        !output_names.insert(name).second)
      return Status::InvalidArgument("visitor " + visitor->name() + " writes layer '" + name +
                                     "', which is empty, the points layer, an input of this "
                                     "pass or written twice");
    OutputPlan plan;
    const LayerKind kind = visitor->output_kind();
    if (kind != LayerKind::kValues && kind != LayerKind::kMesh)
      return Status::InvalidArgument("visitor " + visitor->name() + " writes a " +
                                     std::string(LayerKindName(kind)) + " layer");
    if (const auto found = by_name.find(name); found != by_name.end()) {
      if (found->second.kind != kind)
        return Status::InvalidArgument("layer '" + name + "' exists and is not a " +
                                       std::string(LayerKindName(kind)) + " layer");
      plan.layer = found->second;
    } else {
      if (next_id == 0xffff) return Status::Unsupported("the layer catalogue is full");
      plan.layer = {next_id++, name, kind};
      plan.is_new = true;
      PutLayer(head, plan.layer);
    }
    plan.record = {visitor->name(), visitor->parameters(), name,
                   scan.tile_size,  scan.stats.points,     false};
    const std::string key = VisitorJobKey(scan.id, plan.layer.id);
    ASBUILT_ASSIGN_OR_RETURN(const auto stored, snapshot.Get(Db::kLedger, key));
    std::optional<VisitorJobRecord> previous;
    if (stored) {
      // An unreadable record cannot vouch for the tiles: the job starts over.
      if (auto decoded = DecodeVisitorJobRecord(*stored); decoded.ok()) previous = *decoded;
    }
    plan.restart = !previous || !previous->SameJob(plan.record);
    plan.had_previous = stored.has_value();
    if (!plan.restart) plan.record.complete = previous->complete;
    plans.push_back(std::move(plan));
  }
  // Old tiles of restarted outputs go in batches of bounded size; the records come last, so an
  // interruption here leaves the old record, and the rerun deletes again.
  std::vector<WriteBatch> deletes(1);
  for (const OutputPlan& plan : plans) {
    if (!plan.restart) continue;
    ASBUILT_RETURN_IF_ERROR(snapshot.ForEach(Db::kTiles, LayerPrefix(scan.id, plan.layer.id),
                                             [&](auto key_bytes, auto) {
                                               if (deletes.back().size() >= 65536)
                                                 deletes.emplace_back();
                                               deletes.back().Delete(Db::kTiles, key_bytes);
                                               return Status::Ok();
                                             }));
  }
  for (const OutputPlan& plan : plans)
    if (plan.restart)
      head.Put(Db::kLedger, VisitorJobKey(scan.id, plan.layer.id),
               EncodeVisitorJobRecord(plan.record));
  {
    ReadSnapshot closed = std::move(snapshot);  // ends before writing: a map growth waits on it
  }
  for (const WriteBatch& batch : deletes)
    if (!batch.empty()) ASBUILT_RETURN_IF_ERROR(store.Apply(batch).status());
  if (!head.empty()) ASBUILT_RETURN_IF_ERROR(store.Apply(head).status());
  return Status::Ok();
}

// One tile on its way through the pipeline.
struct Work {
  TileCoord coord;
  std::vector<TileCoord> halo_coords;
  std::vector<std::shared_ptr<const DecodedPoints>> halo;
  std::vector<std::vector<std::uint8_t>> halo_blobs;  // cache misses, read, not yet decoded
  std::vector<bool> halo_read;
  std::uint64_t snapshot_txn = 0;
  std::vector<std::vector<std::uint8_t>> input_blobs;
  std::unique_ptr<TileContext> context;
  std::vector<std::vector<std::uint8_t>> encoded;
  std::uint64_t points = 0;
};

std::size_t InFlightLimit(const SchedulerOptions& options, std::uint32_t tile_size,
                          std::size_t visitors) {
  const std::size_t by_threads = 2 * std::size_t{std::max(1u, options.threads)} + 2;
  if (options.max_tiles_in_flight > 0) return std::min(options.max_tiles_in_flight, by_threads);
  // A tile in flight holds its decoded points and lookup (~32 B/cell), its outputs and their
  // encodings (~40 B/cell per visitor) and up to 12 pinned halo tiles, which the cache counts.
  const std::uint64_t per_tile = std::uint64_t{tile_size} * tile_size * (32 + 40 * visitors);
  const std::uint64_t by_memory = options.memory_bytes / 4 / std::max<std::uint64_t>(1, per_tile);
  return static_cast<std::size_t>(std::clamp<std::uint64_t>(by_memory, 1, by_threads));
}

}  // namespace

Result<VisitorPassStats> RunVisitors(TileStore& store, const ScanInfo& scan,
                                     const std::vector<const Visitor*>& visitors,
                                     const SchedulerOptions& options) {
  if (visitors.empty()) return Status::InvalidArgument("no visitor to run");
  int halo = 0;
  for (const Visitor* visitor : visitors) {
    if (visitor->halo() != 0 && visitor->halo() != 1)
      return Status::InvalidArgument("visitor " + visitor->name() + " asks for a halo of " +
                                     std::to_string(visitor->halo()) + " (0 or 1)");
    halo = std::max(halo, visitor->halo());
    ASBUILT_RETURN_IF_ERROR(visitor->CheckScan(scan).WithContext(visitor->name() + ": scan " +
                                                                 std::to_string(scan.id)));
  }
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  std::vector<OutputPlan> plans;
  std::vector<LayerInfo> inputs;
  ASBUILT_RETURN_IF_ERROR(PrepareOutputs(store, scan, visitors, plans, inputs));

  VisitorPassStats stats;
  for (const OutputPlan& plan : plans) {
    stats.output_layers.push_back(plan.layer.id);
    stats.restarted = stats.restarted || (plan.restart && plan.had_previous);
  }
  std::vector<TileCoord> work_list;
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<bool> with_points,
                             PresentTiles(snapshot, scan.id, kPointsLayer, grid));
    std::vector<std::vector<bool>> done;
    for (const OutputPlan& plan : plans) {
      ASBUILT_ASSIGN_OR_RETURN(auto present, PresentTiles(snapshot, scan.id, plan.layer.id, grid));
      done.push_back(std::move(present));
    }
    for (std::uint32_t i = 0; i < grid.tile_count(); ++i) {
      if (!with_points[i]) continue;
      ++stats.tiles;
      const bool all_done =
          std::all_of(done.begin(), done.end(), [&](const auto& present) { return present[i]; });
      if (all_done) {
        ++stats.tiles_done_before;
        continue;
      }
      work_list.push_back({static_cast<std::uint16_t>(i / grid.tile_cols()),
                           static_cast<std::uint16_t>(i % grid.tile_cols())});
    }
  }
  if (options.progress) {
    options.progress->SetTotal(stats.tiles);
    options.progress->Advance(stats.tiles_done_before, 0);
  }

  stats.in_flight_limit = InFlightLimit(options, scan.tile_size, visitors.size());
  // Neighbours are shared through the cache; a sweep in key order needs the tile rows above, at
  // and below the visited one (about 32 B per cell decoded), never more. Without a halo every
  // tile is decoded exactly once, so caching would only fill fresh memory.
  const std::uint64_t sweep_bytes =
      3ull * grid.tile_cols() * std::uint64_t{scan.tile_size} * scan.tile_size * 32;
  TileCache cache(std::min<std::uint64_t>(options.memory_bytes / 2, 2 * sweep_bytes));
  WriterOptions writer_options;
  writer_options.queue_bytes =
      std::clamp<std::uint64_t>(options.memory_bytes / 8, 1u << 20, 64u << 20);
  writer_options.max_txn_bytes = std::min<std::uint64_t>(32u << 20, writer_options.queue_bytes);
  TileWriter writer(store, writer_options);

  Status failure;
  std::mutex failure_mutex;
  auto fail = [&](Status status) {
    std::lock_guard lock(failure_mutex);
    if (failure.ok()) failure = std::move(status);
  };
  auto failed = [&] {
    std::lock_guard lock(failure_mutex);
    return !failure.ok();
  };
  std::size_t next = 0;
  std::atomic<std::size_t> in_flight{0}, max_in_flight{0};
  std::atomic<std::uint64_t> visited{0}, points_visited{0};
  bool cancelled = false;

  auto next_stage = [&](tbb::flow_control& control) -> std::shared_ptr<Work> {
    if (options.cancel && options.cancel->load()) cancelled = true;
    if (next >= work_list.size() || cancelled || failed()) {
      control.stop();
      return nullptr;
    }
    auto work = std::make_shared<Work>();
    work->coord = work_list[next++];
    work->halo_coords = HaloTiles(grid, work->coord, halo);
    const std::size_t now = in_flight.fetch_add(1) + 1;
    std::size_t seen = max_in_flight.load();
    while (now > seen && !max_in_flight.compare_exchange_weak(seen, now)) {
    }
    return work;
  };

  auto read_stage = [&](std::shared_ptr<Work> work) -> std::shared_ptr<Work> {
    if (!work || failed()) return work;
    const std::size_t n = work->halo_coords.size();
    work->halo.resize(n);
    work->halo_blobs.resize(n);
    work->halo_read.assign(n, false);
    auto snapshot = store.Snapshot();
    if (!snapshot.ok()) {
      fail(snapshot.status());
      return work;
    }
    work->snapshot_txn = snapshot->txn_id();
    for (std::size_t i = 0; i < n; ++i) {
      const TileKey key{scan.id, kPointsLayer, work->halo_coords[i].row, work->halo_coords[i].col};
      if (TileHandle cached = cache.Find(key)) {
        work->halo[i] = std::static_pointer_cast<const DecodedPoints>(cached);
        continue;
      }
      auto blob = snapshot->Get(Db::kTiles, EncodeTileKey(key));
      if (!blob.ok()) {
        fail(blob.status());
        return work;
      }
      if (!*blob) continue;  // a tile without returns is not stored
      work->halo_blobs[i].assign((*blob)->begin(), (*blob)->end());
      work->halo_read[i] = true;
    }
    for (const LayerInfo& input : inputs) {
      const TileKey key{scan.id, input.id, work->coord.row, work->coord.col};
      auto blob = snapshot->Get(Db::kTiles, EncodeTileKey(key));
      if (!blob.ok()) {
        fail(blob.status());
        return work;
      }
      if (!*blob) {
        fail(Status::NotFound("input layer '" + input.name + "' has no " + DescribeTileKey(key) +
                              "; run the visitor that writes it first"));
        return work;
      }
      work->input_blobs.emplace_back((*blob)->begin(), (*blob)->end());
    }
    return work;
  };

  auto decode_stage = [&](std::shared_ptr<Work> work) -> std::shared_ptr<Work> {
    if (!work || failed()) return work;
    for (std::size_t i = 0; i < work->halo.size(); ++i) {
      if (!work->halo_read[i]) continue;
      const TileCoord coord = work->halo_coords[i];
      const TileKey key{scan.id, kPointsLayer, coord.row, coord.col};
      auto tile = DecodePointTile(work->halo_blobs[i]);
      if (!tile.ok()) {
        fail(tile.status().WithContext(DescribeTileKey(key)));
        return work;
      }
      if (!(tile->header.key == key) || tile->header.width != grid.TileWidth(coord) ||
          tile->header.height != grid.TileHeight(coord)) {
        fail(Status::Corruption(DescribeTileKey(key) + ": holds the content of " +
                                DescribeTileKey(tile->header.key) + " or a wrong size"));
        return work;
      }
      auto decoded = std::make_shared<const DecodedPoints>(std::move(tile).value());
      if (work->halo_coords.size() > 1) cache.Insert(key, decoded, work->snapshot_txn);
      work->halo[i] = std::move(decoded);
      work->halo_blobs[i] = {};
    }
    if (!work->halo[0]) {
      fail(Status::Internal(
          DescribeTileKey({scan.id, kPointsLayer, work->coord.row, work->coord.col}) +
          " vanished during the pass"));
      return work;
    }
    work->context = std::make_unique<TileContext>(
        scan, grid, work->coord, std::move(work->halo_coords), std::move(work->halo));
    work->points = work->context->points().size();
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      auto tile = DecodeLayerTile(work->input_blobs[i]);
      const TileKey key{scan.id, inputs[i].id, work->coord.row, work->coord.col};
      if (!tile.ok()) {
        fail(tile.status().WithContext(DescribeTileKey(key)));
        return work;
      }
      if (!(tile->header.key == key) || tile->count != work->points) {
        fail(Status::Corruption(DescribeTileKey(key) + " holds " + std::to_string(tile->count) +
                                " values for " + std::to_string(work->points) +
                                " points, or another tile's key"));
        return work;
      }
      work->context->AddInput(inputs[i].name, std::move(tile).value());
    }
    work->input_blobs.clear();
    for (const OutputPlan& plan : plans)
      work->context->AddOutput({scan.id, plan.layer.id, work->coord.row, work->coord.col},
                               plan.layer.kind);
    return work;
  };

  auto visit_stage = [&](std::shared_ptr<Work> work) -> std::shared_ptr<Work> {
    if (!work || failed()) return work;
    TileContext& context = *work->context;
    for (std::size_t v = 0; v < visitors.size(); ++v) {
      context.SelectVisitor(v, visitors[v]->halo());
      const std::string where =
          visitors[v]->name() + ": " +
          DescribeTileKey({scan.id, kPointsLayer, work->coord.row, work->coord.col});
      if (Status status = visitors[v]->Visit(context); !status.ok()) {
        fail(status.WithContext(where));
        return work;
      }
      const std::uint64_t held = plans[v].layer.kind == LayerKind::kMesh
                                     ? context.mesh_outputs()[v].vertex_count
                                     : context.outputs()[v].count;
      if (held != work->points) {
        fail(Status::Internal(where + ": output holds " + std::to_string(held) +
                              " points, the tile " + std::to_string(work->points)));
        return work;
      }
    }
    return work;
  };

  auto encode_stage = [&](std::shared_ptr<Work> work) -> std::shared_ptr<Work> {
    if (!work || failed()) return work;
    LayerCodecOptions codec;
    codec.zstd_level = options.zstd_level;
    MeshCodecOptions mesh_codec;
    mesh_codec.zstd_level = options.zstd_level;
    for (std::size_t v = 0; v < plans.size(); ++v) {
      auto blob = plans[v].layer.kind == LayerKind::kMesh
                      ? EncodeMeshTile(work->context->mesh_outputs()[v], mesh_codec)
                      : EncodeLayerTile(work->context->outputs()[v], codec);
      if (!blob.ok()) {
        fail(blob.status().WithContext("output"));
        return work;
      }
      work->encoded.push_back(std::move(blob).value());
    }
    return work;
  };

  // Finished tiles that arrive in quick succession go to the writer a few at a time: one Submit
  // per tile woke the writer thread for each (a futex round trip, the no-op pass's largest cost
  // beyond reading). A tile's outputs still commit together, so resume is unchanged; what is
  // pending is submitted at the end, after a cancel too.
  WriteBatch pending;
  std::uint64_t pending_tiles = 0, pending_points = 0;
  auto last_arrival = std::chrono::steady_clock::now();
  auto submit_pending = [&] {
    if (pending_tiles == 0) return;
    const std::uint64_t tiles = pending_tiles, points = pending_points;
    Status status = writer.Submit(std::move(pending), [&, tiles, points] {
      visited.fetch_add(tiles);
      points_visited.fetch_add(points);
      if (options.progress) options.progress->Advance(tiles, points);
    });
    pending = WriteBatch();
    pending_tiles = pending_points = 0;
    if (!status.ok()) fail(status);
  };
  auto write_stage = [&](std::shared_ptr<Work> work) {
    if (!work) return;
    if (!failed() && work->encoded.size() == plans.size()) {
      for (std::size_t i = 0; i < plans.size(); ++i)
        pending.Put(Db::kTiles,
                    EncodeTileKey({scan.id, plans[i].layer.id, work->coord.row, work->coord.col}),
                    std::move(work->encoded[i]));
      ++pending_tiles;
      pending_points += work->points;
      // Held only while tiles arrive quickly: a slow visitor's tiles go at once, so commits and
      // progress follow it as closely as before.
      const auto now = std::chrono::steady_clock::now();
      const bool quick = now - last_arrival < kQuickArrival;
      last_arrival = now;
      if (!quick || pending_tiles >= kTilesPerSubmit || pending.bytes() >= kBytesPerSubmit)
        submit_pending();
    }
    in_flight.fetch_sub(1);
  };

  tbb::task_arena arena(static_cast<int>(std::max(1u, options.threads)));
  arena.execute([&] {
    using WorkPtr = std::shared_ptr<Work>;
    tbb::parallel_pipeline(
        stats.in_flight_limit,
        tbb::make_filter<void, WorkPtr>(tbb::filter_mode::serial_in_order, next_stage) &
            tbb::make_filter<WorkPtr, WorkPtr>(tbb::filter_mode::parallel, read_stage) &
            tbb::make_filter<WorkPtr, WorkPtr>(tbb::filter_mode::parallel, decode_stage) &
            tbb::make_filter<WorkPtr, WorkPtr>(tbb::filter_mode::parallel, visit_stage) &
            tbb::make_filter<WorkPtr, WorkPtr>(tbb::filter_mode::parallel, encode_stage) &
            tbb::make_filter<WorkPtr, void>(tbb::filter_mode::serial_in_order, write_stage));
  });
  submit_pending();  // after a failure elsewhere these tiles are still whole and valid
  if (Status flushed = writer.Flush(); !flushed.ok()) fail(flushed);
  stats.tiles_visited = visited.load();
  stats.points_visited = points_visited.load();
  stats.max_in_flight = max_in_flight.load();
  stats.cache = cache.counters();
  if (!failure.ok()) return failure;
  if (cancelled && stats.tiles_done_before + stats.tiles_visited < stats.tiles)
    return Status::Cancelled("scan " + std::to_string(scan.id) + ": interrupted after " +
                             std::to_string(stats.tiles_done_before + stats.tiles_visited) +
                             " of " + std::to_string(stats.tiles) +
                             " tiles; finished tiles are committed, rerun the same command to "
                             "resume");
  WriteBatch finish;
  for (OutputPlan& plan : plans) {
    if (plan.record.complete) continue;
    plan.record.complete = true;
    finish.Put(Db::kLedger, VisitorJobKey(scan.id, plan.layer.id),
               EncodeVisitorJobRecord(plan.record));
  }
  if (!finish.empty()) ASBUILT_RETURN_IF_ERROR(store.Apply(finish).status());
  return stats;
}

}  // namespace asbuilt
