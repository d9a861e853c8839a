// LayerWriter: the one way to write derived layers of a scan — the visitor scheduler's outputs,
// detection's labels, and the layers later jobs add.
//
// Owns the write protocol of a layer job:
//   1. Begin: find each layer in the catalogue or allocate it (ids from kFirstCustomLayer up),
//      and compare its job record (engine/tiles/layer_job_record.hpp) with this job's. Equal
//      records resume: the tiles present were written by this job and are kept. Any other, or
//      LayerResume::kStartOver, starts the layer over: its record is deleted first (with the new
//      catalogue entries, in one transaction), then its tiles in bounded batches, then this job's
//      record goes in marked incomplete. An interruption anywhere leaves no record or an
//      incomplete one, never a complete record over tiles of another job.
//   2. Put: one tile's outputs (one blob per layer), committed together through the single
//      TileWriter thread, so a tile is done when its output tiles exist. Tiles arriving in quick
//      succession are grouped into one submission (waking the writer thread per tile was a
//      measurable cost of fast passes); a slow job's tiles go at once, so its commits and
//      progress follow it.
//   3. Finish: everything queued committed, then the records marked complete. Flush alone (after
//      a cancel or a failure) commits what was queued — whole, valid tiles — and leaves the
//      records incomplete, so a rerun resumes.
// Memory: the writer queue holds at most an eighth of `memory_bytes` (1 MiB to 64 MiB).
// Thread-safety: Put/Flush/Finish from one thread at a time (the scheduler's serial write
// stage); `committed` runs on the writer thread. One LayerWriter per archive at a time (the
// caller holds the ArchiveLock). REQUIRES: no snapshot of the calling thread is open during
// Begin, Flush and Finish (a map growth waits for open snapshots).
#pragma once

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/tiles/layer_job_record.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {

// One layer a job writes.
struct LayerJob {
  std::string layer;
  LayerKind kind = LayerKind::kValues;  // kValues or kMesh
  std::string producer;                 // recorded: a visitor's name, "detect", ...
  std::string parameters;               // canonical text; equal text means equal results
};

enum class LayerResume : std::uint8_t { kResume, kStartOver };

struct LayerWriterOptions {
  LayerResume resume = LayerResume::kResume;
  std::uint64_t memory_bytes = 1ull << 30;
  // Called on the writer thread after each commit with the tiles and points it held.
  std::function<void(std::uint64_t tiles, std::uint64_t points)> committed;
};

class LayerWriter {
 public:
  struct Output {
    LayerInfo layer;
    bool started_over = false;  // its old tiles (if any) were deleted
    bool had_previous = false;  // a record of an earlier job existed
    bool complete = false;      // an earlier run of this same job finished it
  };

  // kInvalidArgument for an empty, "points" or repeated layer name, a kind other than values or
  // mesh, or an existing layer of another kind; kUnsupported when the catalogue is full; errors
  // of the store.
  static Result<std::unique_ptr<LayerWriter>> Begin(TileStore& store, const ScanInfo& scan,
                                                    std::vector<LayerJob> jobs,
                                                    LayerWriterOptions options);
  ~LayerWriter();
  LayerWriter(const LayerWriter&) = delete;
  LayerWriter& operator=(const LayerWriter&) = delete;

  const std::vector<Output>& outputs() const { return outputs_; }
  // Row-major tile indices whose output tiles all exist (written by an earlier run of this job).
  Result<std::vector<bool>> DoneTiles() const;

  // Queues the outputs of `tile` (blobs[i] for outputs()[i]) holding `points` points.
  // REQUIRES: blobs.size() == outputs().size().
  Status Put(TileCoord tile, std::vector<std::vector<std::uint8_t>> blobs, std::uint64_t points);
  // Commits everything queued; the job stays incomplete.
  Status Flush();
  // Commits everything queued and marks every output complete.
  Status Finish();

 private:
  LayerWriter(TileStore& store, const ScanInfo& scan, std::vector<LayerJob> jobs,
              LayerWriterOptions options);
  Status Prepare();
  Status SubmitPending();

  TileStore& store_;
  const ScanInfo scan_;
  const std::vector<LayerJob> jobs_;
  LayerWriterOptions options_;
  std::vector<Output> outputs_;
  std::vector<LayerJobRecord> records_;
  std::unique_ptr<TileWriter> writer_;
  WriteBatch pending_;
  std::uint64_t pending_tiles_ = 0, pending_points_ = 0;
  std::chrono::steady_clock::time_point last_arrival_;
};

// Whether `scan`'s layer `layer` was written to the end by `producer` for the scan as it is now
// (its record is complete and counts the scan's points).
Result<bool> LayerComplete(const ReadSnapshot& snapshot, const ScanInfo& scan,
                           std::string_view layer, std::string_view producer);
// Whether the snapshot's store holds, for `scan`, a complete job record of each of `jobs` (the
// same producer, parameters, layer, tile size and points: what LayerWriter would resume as done).
Result<bool> LayerJobsComplete(const ReadSnapshot& snapshot, const ScanInfo& scan,
                               const std::vector<LayerJob>& jobs);
// Ok when every scan of `scans` has `layer` complete (LayerComplete); else kNotFound naming the
// scans that have not, and the command that writes it (`command`, e.g. "normals"), so that a job
// over several scans refuses before it starts rather than failing at the first scan without it.
Status RequireCompleteLayer(const ReadSnapshot& snapshot, const std::vector<ScanInfo>& scans,
                            std::string_view layer, std::string_view producer,
                            std::string_view command);

}  // namespace asbuilt
