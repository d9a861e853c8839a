// Sharded job: the library half of a job over the scans of an archive whose scans lie in several
// stores — the base and the shards of a distributed ingest (issue 24) — run by one process or by
// the workers of an MPI job (tools/cluster/cluster_job.hpp places it; nothing here knows MPI).
//
// Owns: the plan of such a job and a worker's part of it. Partitions are scans, and a scan is
// processed where it lies: each store holding chosen scans is written by exactly one worker
// (AssignShards of the stores' points: LMDB has one writer), so the results land beside the
// points, the federated archive (archive_federation.hpp) reads them before any merge, and
// `merge` only copies. The output layers' catalogue entries are decided once, over the union of
// every store's catalogue, as a single-process run on the merged archive allocates them (an
// existing name keeps its id, a new one takes the next id after the largest), and put into
// each store before its job writes — so every tile key, layer entry and job record a worker
// writes is byte for byte the single-process run's. The plan travels between workers as text.
// Row bands: a scan too large for one worker's share is split into bands of tile rows (the rule
// at PlanShardedJob), each band's tiles visited by a worker that reads the scan — the band and
// the halo rows its visitors need — from the scan's store read-only and writes the band's layer
// tiles into a band store of its own (`<archive>/bands/<worker>`: LMDB has one writer); when every
// band is done, FoldBands (band_fold.hpp) copies them into the scan's store, so every reader and
// `merge` find the scan's layers where its points are, as after one process.
// Thread-safety: free functions; RunWorkerStores opens each of its stores for writing in turn
// (one environment per archive and process).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// A layer a job writes: its name and kind (the visitor's output, detection's labels).
struct OutputLayer {
  std::string name;
  LayerKind kind = LayerKind::kValues;
};

// One store of the job: its directory, the worker that writes it, the chosen scans it holds.
struct JobStore {
  std::string directory;
  std::uint32_t worker = 0;
  std::vector<std::uint32_t> scans;  // ids, ascending
  std::uint64_t points = 0;          // of those scans
  friend bool operator==(const JobStore&, const JobStore&) = default;
};

// A band of a scan's tile rows: visited by `worker`, which reads the scan from `home` (read-only)
// and writes the band's output tiles and job records into `directory`, its band store.
struct JobBand {
  std::uint32_t scan = 0;
  std::uint32_t row_begin = 0, row_end = 0;  // tile rows [begin, end)
  std::uint32_t worker = 0;
  std::uint64_t points = 0;  // the scan's points times the band's share of its tile rows
  std::string home, directory;
  friend bool operator==(const JobBand&, const JobBand&) = default;
};

struct ShardedJobPlan {
  std::uint32_t workers = 1;
  std::vector<JobStore> stores;   // those holding chosen scans: the base first, shards in order
  std::vector<JobBand> bands;     // by scan, then row
  std::vector<LayerInfo> layers;  // the outputs' catalogue entries
  std::uint64_t points() const;
  std::size_t scans() const;  // a banded scan counts once
};

// `<archive>/bands/<worker>`: the band store of a worker.
std::string BandDirectory(const std::string& archive, std::uint32_t worker);

// The plan for `outputs` over the scans `scan` names (id or name; empty: all) of `archive` (its
// base and the shards its catalogue names), each store given to one of `workers`. With
// `row_bands` (tile-local jobs: the visitors), a scan holding more than a worker's share of the
// job's points (the points over the workers, rounded up) is split into ceil(points / share)
// bands of equal tile rows (at most one a tile row), and the stores' remaining scans and the
// bands are placed together (AssignShards of their points). With `row_bands` and fewer stores
// than workers (an unsharded archive of many scans), the units placed are the scans and bands,
// not the stores: a store is written by the worker its first scan went to, and each of its
// scans placed on another worker is a band of all its tile rows (folded as any band is). kNotFound
// for a missing archive, an unknown scan or no scan at all; kBadInput when stores disagree on an
// output layer's id or kind (shards of another archive).
Result<ShardedJobPlan> PlanShardedJob(const std::string& archive, const std::string& scan,
                                      const std::vector<OutputLayer>& outputs,
                                      std::uint32_t workers, bool row_bands = false);

// The plan as text (lines; directories last on their line) and back (kCorruption naming the
// line).
std::string EncodeJobPlan(const ShardedJobPlan& plan);
Result<ShardedJobPlan> DecodeJobPlan(const std::string& text);

// Puts the plan's layer entries `store` lacks (kBadInput when it holds one of those names or ids
// otherwise). REQUIRES: the caller holds the store's archive lock.
Status EnsureJobLayers(TileStore& store, const std::vector<LayerInfo>& layers);

// `worker`'s part: each of its stores opened for writing, its layer entries ensured under its
// archive lock (released before `work`, whose job takes it), and `work(store, which)` run
// (`which.scans` the scans to process there); the first failure ends it.
// Then each of its bands: its band store opened (made when missing) for writing with the layer
// entries ensured, the scan's store opened read-only, and `band(home, band_store, which)` run.
// kInternal when the plan has bands of this worker and `band` is empty.
using StoreWork = std::function<Status(TileStore& store, const JobStore& which)>;
using BandWork =
    std::function<Status(const TileStore& home, TileStore& band_store, const JobBand& which)>;
Status RunWorkerStores(const ShardedJobPlan& plan, std::uint32_t worker, const StoreWork& work,
                       const BandWork& band = {});

}  // namespace asbuilt
