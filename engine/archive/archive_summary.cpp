#include "engine/archive/archive_summary.hpp"

#include <map>

#include "storage/blob_codec.hpp"
#include "storage/model_store.hpp"
#include "storage/tile_key.hpp"

namespace asbuilt {

Result<ArchiveSummary> SummarizeArchive(const TileStore& store) {
  ArchiveSummary summary;
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  summary.snapshot = snapshot.txn_id();
  ASBUILT_ASSIGN_OR_RETURN(summary.settings, ReadSettings(snapshot));
  ASBUILT_ASSIGN_OR_RETURN(summary.scans, ReadScans(snapshot));
  ASBUILT_ASSIGN_OR_RETURN(summary.layers, ReadLayers(snapshot));
  for (const ScanInfo& scan : summary.scans)
    summary.points += scan.stats.points;

  std::map<std::pair<std::uint32_t, std::uint16_t>, LayerUsage> usage;
  ASBUILT_RETURN_IF_ERROR(snapshot.ForEach(Db::kTiles, {}, [&](auto key_bytes, auto value) {
    ASBUILT_ASSIGN_OR_RETURN(const TileKey key, DecodeTileKey(key_bytes));
    LayerUsage& entry = usage[{key.scan, key.layer}];
    entry.scan = key.scan;
    entry.layer = key.layer;
    ++entry.tiles;
    entry.bytes += value.size();
    // A damaged header is verify's business; info still counts the stored bytes.
    if (const auto raw = PeekBlobRawSize(value); raw.ok()) entry.raw_bytes += *raw;
    return Status::Ok();
  }));
  for (auto& [ids, entry] : usage) {
    entry.name = "layer " + std::to_string(entry.layer);
    for (const LayerInfo& layer : summary.layers)
      if (layer.id == entry.layer) entry.name = layer.name;
    summary.tile_bytes += entry.bytes;
    summary.tile_raw_bytes += entry.raw_bytes;
    if (entry.layer == kPointsLayer) summary.point_layer_bytes += entry.bytes;
    summary.usage.push_back(entry);
  }
  ASBUILT_ASSIGN_OR_RETURN(const FeatureModel model, ReadModel(snapshot));
  summary.model_version = model.version;
  for (const Feature& f : model.features)
    ++summary.model_features[std::string(FeatureTypeName(f.geometry))];
  summary.disk_bytes = store.disk_bytes();
  return summary;
}

}  // namespace asbuilt
