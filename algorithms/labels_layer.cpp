#include "algorithms/labels_layer.hpp"

#include <algorithm>

#include "engine/visitor_ledger.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_key.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {
namespace {

std::vector<std::uint8_t> LayerPrefix(std::uint32_t scan, std::uint16_t layer) {
  const auto key = EncodeTileKey({scan, layer, 0, 0});
  return {key.begin(), key.begin() + 6};
}

// The catalogue entry of the labels layer, allocated (and returned with `is_new`) when missing.
Result<LayerInfo> LabelsLayerInfo(const ReadSnapshot& snapshot, bool& is_new) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<LayerInfo> catalogue, ReadLayers(snapshot));
  std::uint16_t next_id = kFirstCustomLayer;
  for (const LayerInfo& layer : catalogue) {
    if (layer.name == kLabelsLayer) {
      if (layer.kind != LayerKind::kValues)
        return Status::InvalidArgument("layer 'labels' exists and is not a value layer");
      is_new = false;
      return layer;
    }
    next_id = std::max<std::uint16_t>(next_id, static_cast<std::uint16_t>(layer.id + 1));
  }
  if (next_id == 0xffff) return Status::Unsupported("the layer catalogue is full");
  is_new = true;
  return LayerInfo{next_id, kLabelsLayer, LayerKind::kValues};
}

}  // namespace

Status WriteLabelsLayer(TileStore& store, const ScanInfo& scan, const DetectLabels& labels,
                        const std::string& parameters) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  if (labels.tiles.size() != grid.tile_count())
    return Status::InvalidArgument("labels for " + std::to_string(labels.tiles.size()) +
                                   " tiles, the scan has " + std::to_string(grid.tile_count()));
  VisitorJobRecord record{"detect",       parameters,        kLabelsLayer,
                          scan.tile_size, scan.stats.points, false};
  LayerInfo layer;
  std::vector<WriteBatch> deletes(1);
  WriteBatch head;
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
    bool is_new = false;
    ASBUILT_ASSIGN_OR_RETURN(layer, LabelsLayerInfo(snapshot, is_new));
    if (is_new) PutLayer(head, layer);
    ASBUILT_RETURN_IF_ERROR(
        snapshot.ForEach(Db::kTiles, LayerPrefix(scan.id, layer.id), [&](auto key, auto) {
          if (deletes.back().size() >= 65536) deletes.emplace_back();
          deletes.back().Delete(Db::kTiles, key);
          return Status::Ok();
        }));
  }  // the snapshot ends before writing: a map growth waits for it
  // The incomplete record first, so an interruption during the deletes or the tiles leaves a
  // record that says the layer is partial.
  WriteBatch started;
  started.Put(Db::kLedger, VisitorJobKey(scan.id, layer.id), EncodeVisitorJobRecord(record));
  ASBUILT_RETURN_IF_ERROR(store.Apply(started).status());
  for (const WriteBatch& batch : deletes)
    if (!batch.empty()) ASBUILT_RETURN_IF_ERROR(store.Apply(batch).status());
  if (!head.empty()) ASBUILT_RETURN_IF_ERROR(store.Apply(head).status());
  {
    TileWriter writer(store);
    WriteBatch batch;
    for (std::uint32_t index = 0; index < grid.tile_count(); ++index) {
      const std::vector<std::uint32_t>& values = labels.tiles[index];
      if (values.empty()) continue;
      const TileCoord coord{static_cast<std::uint16_t>(index / grid.tile_cols()),
                            static_cast<std::uint16_t>(index % grid.tile_cols())};
      LayerTile tile;
      tile.header.key = {scan.id, layer.id, coord.row, coord.col};
      tile.header.width = static_cast<std::uint16_t>(grid.TileWidth(coord));
      tile.header.height = static_cast<std::uint16_t>(grid.TileHeight(coord));
      tile.count = static_cast<std::uint32_t>(values.size());
      tile.channels.push_back({kLabelsChannel, 1, values});
      ASBUILT_ASSIGN_OR_RETURN(auto blob, EncodeLayerTile(tile));
      batch.Put(Db::kTiles, EncodeTileKey(tile.header.key), std::move(blob));
      if (batch.bytes() >= (4u << 20)) {
        ASBUILT_RETURN_IF_ERROR(writer.Submit(std::move(batch)));
        batch = WriteBatch();
      }
    }
    if (!batch.empty()) ASBUILT_RETURN_IF_ERROR(writer.Submit(std::move(batch)));
    ASBUILT_RETURN_IF_ERROR(writer.Flush());
  }
  record.complete = true;
  WriteBatch finish;
  finish.Put(Db::kLedger, VisitorJobKey(scan.id, layer.id), EncodeVisitorJobRecord(record));
  return store.Apply(finish).status();
}

Result<bool> LabelsLayerComplete(const TileStore& store, const ScanInfo& scan) {
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  bool is_new = false;
  ASBUILT_ASSIGN_OR_RETURN(const LayerInfo layer, LabelsLayerInfo(snapshot, is_new));
  if (is_new) return false;
  ASBUILT_ASSIGN_OR_RETURN(const auto stored,
                           snapshot.Get(Db::kLedger, VisitorJobKey(scan.id, layer.id)));
  if (!stored) return false;
  ASBUILT_ASSIGN_OR_RETURN(const VisitorJobRecord record, DecodeVisitorJobRecord(*stored));
  return record.visitor == "detect" && record.complete && record.points == scan.stats.points;
}

}  // namespace asbuilt
