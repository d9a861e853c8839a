#include "engine/ingest/pipeline/source_replace.hpp"

#include <algorithm>
#include <span>

#include "engine/tiles/layer_job_record.hpp"
#include "storage/archive_meta.hpp"
#include "storage/image_blob.hpp"
#include "storage/overview_blob.hpp"
#include "storage/tile_key.hpp"

namespace asbuilt {
namespace {

std::span<const std::uint8_t> Bytes(const std::string& text) {
  return {reinterpret_cast<const std::uint8_t*>(text.data()), text.size()};
}

// Whether `scan` has a tile of `layer` or a job record for it.
Result<bool> HasLayer(const ReadSnapshot& snapshot, std::uint32_t scan, std::uint16_t layer) {
  bool found = false;
  const auto prefix = LayerKeyPrefix(scan, layer);
  ASBUILT_RETURN_IF_ERROR(
      snapshot.ForEachUntil(Db::kTiles, prefix, {}, [&](auto, auto) -> Result<ReadSnapshot::Walk> {
        found = true;
        return ReadSnapshot::Walk::kStop;
      }));
  if (found) return true;
  ASBUILT_ASSIGN_OR_RETURN(const auto record, snapshot.Get(Db::kLedger, LayerJobKey(scan, layer)));
  return record.has_value();
}

// `more` added to `layers` where missing (an interrupted replace noted them before deleting).
void AddLayers(std::vector<std::string>& layers, const std::vector<std::string>& more) {
  for (const std::string& layer : more)
    if (std::find(layers.begin(), layers.end(), layer) == layers.end()) layers.push_back(layer);
}

}  // namespace

Result<std::vector<std::string>> DerivedLayers(const ReadSnapshot& snapshot, std::uint32_t scan) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> layers, ReadLayers(snapshot));
  std::vector<std::string> names;
  for (const LayerInfo& layer : layers) {
    // The points and their attributes are the ingest's own (made again), not derived.
    if (layer.id == kPointsLayer || layer.id == kAttributesLayer) continue;
    ASBUILT_ASSIGN_OR_RETURN(const bool present, HasLayer(snapshot, scan, layer.id));
    if (present) names.push_back(layer.name);
  }
  return names;
}

Result<std::vector<ReplacedScan>> PlanReplace(const TileStore& store,
                                              const SourceProgress& recorded) {
  // An interrupted replace: its new scans published so far hold the first planned ids, the rest
  // of its plan has not been reached.
  const bool interrupted = !recorded.done && !recorded.replacing.empty();
  const std::vector<ReplacedScan> none;
  const std::vector<ReplacedScan>& before = interrupted ? recorded.replacing : none;
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  std::vector<ReplacedScan> plan;
  for (std::size_t k = 0; k < recorded.scans.size(); ++k) {
    ReplacedScan scan;
    scan.id = recorded.scans[k];
    ASBUILT_ASSIGN_OR_RETURN(const auto info, ReadScan(snapshot, scan.id));
    scan.name = k < before.size() ? before[k].name : info ? info->name : std::string();
    ASBUILT_ASSIGN_OR_RETURN(scan.layers, DerivedLayers(snapshot, scan.id));
    if (k < before.size()) AddLayers(scan.layers, before[k].layers);
    plan.push_back(std::move(scan));
  }
  for (std::size_t k = recorded.scans.size(); k < before.size(); ++k)
    plan.push_back(before[k]);
  return plan;
}

Result<SourceProgress> BeginReplace(TileStore& store, const SourceProgress& recorded,
                                    const SourceProgress& identity) {
  ASBUILT_ASSIGN_OR_RETURN(std::vector<ReplacedScan> plan, PlanReplace(store, recorded));
  // A scan that was half written and is not replaced was never visible: its tiles go first
  // (an interruption here leaves the record that says so).
  const bool planned = std::any_of(plan.begin(), plan.end(), [&](const ReplacedScan& scan) {
    return scan.id == recorded.scan_id;
  });
  if (!recorded.done && recorded.in_scan && !planned)
    ASBUILT_RETURN_IF_ERROR(DeleteScanData(store, recorded.scan_id, false));
  SourceProgress progress;
  progress.path = identity.path;
  progress.size = identity.size;
  progress.mtime_ns = identity.mtime_ns;
  progress.replacing = std::move(plan);
  WriteBatch batch;
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
    for (const ReplacedScan& scan : progress.replacing) {
      DeleteScanRecord(batch, scan.id);
      ASBUILT_RETURN_IF_ERROR(
          snapshot.ForEach(Db::kLedger, Bytes(LayerJobScanPrefix(scan.id)), [&](auto key, auto) {
            batch.Delete(Db::kLedger, key);
            return Status::Ok();
          }));
    }
  }
  // Nothing published to replace: the source starts over as if new.
  const std::string key = LedgerKey(progress.path);
  if (progress.replacing.empty())
    batch.Delete(Db::kLedger, key);
  else
    batch.Put(Db::kLedger, key, EncodeSourceProgress(progress));
  ASBUILT_RETURN_IF_ERROR(store.Apply(batch).status());
  return progress;
}

Status ClearReplaced(TileStore& store, SourceProgress& progress) {
  for (const ReplacedScan& scan : progress.replacing) {
    ASBUILT_RETURN_IF_ERROR(DeleteImageChunks(store, scan.id));
    ASBUILT_RETURN_IF_ERROR(DeleteOverviews(store, scan.id));
    ASBUILT_RETURN_IF_ERROR(store.DeletePrefix(Db::kTiles, ScanKeyPrefix(scan.id)).status());
  }
  progress.replace_cleared = true;
  return Status::Ok();
}

}  // namespace asbuilt
