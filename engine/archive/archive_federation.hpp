// FederatedArchive: an archive seen as one while a distributed job's shards are not merged
// (issue 24): its base store and every shard its catalogue (storage/shard_catalogue.hpp) names.
//
// Owns: opening the base and the shards that exist (a shard not started yet holds nothing),
// finding the store that holds a scan, and `info`'s summary over all of them. A scan lives in
// exactly one store (shards take disjoint scan ids from the job's plan), so readers of one scan
// (exports, images, visitors) run unchanged on the store FindScan names. An archive without a
// catalogue is its base alone.
// Thread-safety: as TileStore (snapshots from any thread); the object is immutable once opened.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/archive/archive_summary.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

class FederatedArchive {
 public:
  // The base (OpenArchive with `options`) and each existing shard, read-only.
  static Result<FederatedArchive> Open(const std::string& archive, const StoreOptions& options);

  const TileStore& base() const { return *stores_.front(); }
  // The base first, then the shards in order.
  const std::vector<std::unique_ptr<TileStore>>& stores() const { return stores_; }
  std::size_t shards() const { return stores_.size() - 1; }

  struct Located {
    const TileStore* store = nullptr;
    ScanInfo scan;
    std::size_t index = 0;  // of `store` in stores(): 0 the base
  };
  // The scan of that id or name and the store that holds it (as FindScan of archive_meta.hpp:
  // kNotFound listing the scans when none matches).
  Result<Located> FindScan(const std::string& id_or_name) const;
  // The stores' pointers, base first, for readers across scans (QueryPointsInBox).
  std::vector<const TileStore*> StorePointers() const;

  // Ok on an archive without shards. Else kUnsupported naming `what`, the archive and its
  // shards, and the way out: a scan's layers written into a shard must take the ids the whole
  // job's plan allots over every store (sharded_job.hpp) — else `merge` meets two layers under
  // one id — and a shard's writer is the job's worker, so a server does not write there.
  Status RefuseLayerWrites(const std::string& archive, const std::string& what) const;

  // Every published scan of every store, by id.
  Result<std::vector<ScanInfo>> Scans() const;
  // The layer catalogue of every store together, by id (a job over the shards puts the same
  // entry into each store it writes: engine/archive/sharded_job.hpp).
  Result<std::vector<LayerInfo>> Layers() const;

 private:
  std::vector<std::unique_ptr<TileStore>> stores_;
};

// What `info` reports of the whole federated archive: the base's settings and model, the scans,
// layers and tile usage of every store together, bytes on disk summed. Equal, but for
// `snapshot` and `disk_bytes`, to the summary of the archive `merge` makes of it.
Result<ArchiveSummary> SummarizeFederated(const FederatedArchive& archive);

}  // namespace asbuilt
