// ValueLayerPass: one value layer of a scan written tile by tile on the calling thread, resumably,
// for layers whose values come from a computation over the whole scan rather than from a visitor
// of one tile and its halo (the distance field to a model, the regions of a segmentation).
//
// Owns: the loop over the scan's tiles with points in key order — the LayerWriter's job record
// first (engine/tiles/layer_writer.hpp: the same job resumes, another starts the layer over),
// a fresh snapshot per tile row (so the writer thread's commits are never held up for long), a
// tile that an earlier run of the same job committed read back and handed to `resumed` instead
// of being computed again, each other tile's channels from `compute` committed whole, the cancel
// flag checked between tiles (what is queued is committed, a rerun resumes), the record marked
// complete last.
// Thread-safety: one pass per archive at a time (the caller holds the ArchiveLock); the callbacks
// run on the calling thread. REQUIRES: no snapshot of the calling thread open.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/tiles/layer_writer.hpp"
#include "storage/archive_meta.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"
#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct ValueLayerTiles {
  // Called before the tiles of each tile row (e.g. to open a view of another layer) and after
  // them, or before the pass stops early (to close it: the writer must not wait on a snapshot of
  // this thread); either may be empty.
  std::function<Status(std::uint16_t row)> begin_row;
  std::function<void()> end_row;
  // The channels of a tile not written yet, one value per point of `points`, in their order.
  std::function<Result<std::vector<LayerChannel>>(TileCoord coord, const PointTile& points)>
      compute;
  // A tile an earlier run of the same job wrote, read back (e.g. for statistics); may be empty.
  std::function<Status(TileCoord coord, const LayerTile& stored)> resumed;
};

struct ValueLayerPassOptions {
  std::string task;  // names the command in the cancel message: "<task>: interrupted"
  std::uint64_t memory_bytes = 1ull << 30;
  const std::atomic<bool>* cancel = nullptr;
  // After each tile: tiles done (resumed included) of tiles with points.
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;
};

struct ValueLayerPassReport {
  std::uint64_t tiles = 0;          // tiles with points
  std::uint64_t tiles_resumed = 0;  // committed by an earlier run of the same job
  std::uint64_t points = 0;
  bool started_over = false;  // an earlier layer of another job was deleted
  LayerInfo layer;
};

// Writes `job` (a kValues layer) for every tile of `scan` that has points. kCancelled when the
// flag was raised (committed tiles stay); errors of `compute`/`resumed`/`begin_row` end the pass
// (queued tiles are committed); kCorruption for a stored tile that does not decode; errors of the
// store and of LayerWriter::Begin.
Result<ValueLayerPassReport> WriteValueLayer(TileStore& store, const ScanInfo& scan,
                                             const LayerJob& job, const ValueLayerTiles& tiles,
                                             const ValueLayerPassOptions& options);

}  // namespace asbuilt
