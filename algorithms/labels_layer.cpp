#include "algorithms/labels_layer.hpp"

#include "engine/tiles/layer_writer.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt {

Status WriteLabelsLayer(TileStore& store, const ScanInfo& scan, const DetectLabels& labels,
                        const std::string& parameters) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  if (labels.tile_count() != grid.tile_count())
    return Status::InvalidArgument("labels for " + std::to_string(labels.tile_count()) +
                                   " tiles, the scan has " + std::to_string(grid.tile_count()));
  // Detection is one global pass, so its layer is never resumed: every run starts it over.
  LayerWriterOptions options;
  options.resume = LayerResume::kStartOver;
  ASBUILT_ASSIGN_OR_RETURN(
      std::unique_ptr<LayerWriter> writer,
      LayerWriter::Begin(store, scan,
                         {{std::string(kLabelsLayer), LayerKind::kValues, "detect", parameters}},
                         options));
  const std::uint16_t layer = writer->outputs()[0].layer.id;
  for (std::uint32_t index = 0; index < grid.tile_count(); ++index) {
    ASBUILT_ASSIGN_OR_RETURN(std::vector<std::uint32_t> values, labels.Tile(index));
    if (values.empty()) continue;
    const TileCoord coord{static_cast<std::uint16_t>(index / grid.tile_cols()),
                          static_cast<std::uint16_t>(index % grid.tile_cols())};
    LayerTile tile;
    tile.header.key = {scan.id, layer, coord.row, coord.col};
    tile.header.width = static_cast<std::uint16_t>(grid.TileWidth(coord));
    tile.header.height = static_cast<std::uint16_t>(grid.TileHeight(coord));
    tile.count = static_cast<std::uint32_t>(values.size());
    const std::size_t count = values.size();
    tile.channels.push_back({std::string(kLabelsChannel), 1, std::move(values)});
    ASBUILT_ASSIGN_OR_RETURN(auto blob, EncodeLayerTile(tile));
    std::vector<std::vector<std::uint8_t>> blobs;
    blobs.push_back(std::move(blob));
    ASBUILT_RETURN_IF_ERROR(writer->Put(coord, std::move(blobs), count));
  }
  return writer->Finish();
}

Result<bool> LabelsLayerComplete(const TileStore& store, const ScanInfo& scan) {
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
  return LayerComplete(snapshot, scan, kLabelsLayer, "detect");
}

}  // namespace asbuilt
