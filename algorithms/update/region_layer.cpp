#include "algorithms/update/region_layer.hpp"

#include <map>
#include <memory>

#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "index/tile_grid.hpp"
#include "storage/layer_tile.hpp"

namespace asbuilt {

Result<RegionLayerReport> WriteRegionLayer(TileStore& store, const ScanInfo& scan,
                                           const SectorMesh& sector,
                                           const std::vector<std::uint32_t>& region,
                                           const RegionLayerOptions& options) {
  if (region.size() != sector.size())
    return Status::InvalidArgument("region ids for " + std::to_string(region.size()) +
                                   " vertices, the sector has " + std::to_string(sector.size()));
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  // The scan's labelled vertices by tile index: (point id, region id).
  std::map<std::size_t, std::vector<std::pair<std::uint32_t, std::uint32_t>>> by_tile;
  for (std::size_t v = 0; v < sector.size(); ++v)
    if (sector.scan[v] == scan.id && region[v] != 0) {
      const VertexHandle& h = sector.handle[v];
      by_tile[std::size_t{h.tile.row} * grid.tile_cols() + h.tile.col].push_back({h.id, region[v]});
    }
  LayerWriterOptions writer_options;
  writer_options.memory_bytes = options.memory_bytes;
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<LayerWriter> writer,
                           LayerWriter::Begin(store, scan,
                                              {{std::string(kRegionsLayer), LayerKind::kValues,
                                                std::string(kRegionsProducer), options.parameters}},
                                              writer_options));
  const std::uint16_t layer = writer->outputs()[0].layer.id;
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<bool> done, writer->DoneTiles());
  RegionLayerReport report;
  std::vector<bool> present;
  {
    ASBUILT_ASSIGN_OR_RETURN(auto reader, ScanReader::Open(store, scan, {}));
    ASBUILT_ASSIGN_OR_RETURN(present, reader->PresentTiles(0));
  }
  for (const bool p : present)
    report.tiles += p ? 1 : 0;
  std::uint64_t finished = 0;
  for (std::uint16_t row = 0; row < grid.tile_rows(); ++row) {
    // One tile row per snapshot, so that the writer thread's commits are not held up.
    ASBUILT_ASSIGN_OR_RETURN(auto reader, ScanReader::Open(store, scan, {}));
    for (std::uint16_t col = 0; col < grid.tile_cols(); ++col) {
      const TileCoord coord{row, col};
      const std::size_t index = std::size_t{row} * grid.tile_cols() + col;
      if (index >= present.size() || !present[index]) continue;
      if (options.cancel != nullptr && options.cancel->load())
        return writer->Flush().ok() ? Status::Cancelled("segment: interrupted")
                                    : Status::Cancelled("segment: interrupted (flush failed)");
      ASBUILT_ASSIGN_OR_RETURN(const std::optional<PointTile> points, reader->ReadPoints(coord));
      if (!points) continue;
      report.points += points->size();
      if (index < done.size() && done[index]) {
        ++report.tiles_resumed;
      } else {
        std::vector<std::uint32_t> values(points->size(), 0);
        if (const auto it = by_tile.find(index); it != by_tile.end())
          for (const auto& [id, r] : it->second)
            if (id < values.size()) values[id] = r, ++report.labelled;
        LayerTile tile;
        tile.header.key = {scan.id, layer, coord.row, coord.col};
        tile.header.width = static_cast<std::uint16_t>(grid.TileWidth(coord));
        tile.header.height = static_cast<std::uint16_t>(grid.TileHeight(coord));
        tile.count = static_cast<std::uint32_t>(values.size());
        tile.channels.push_back({std::string(kRegionChannel), 1, std::move(values)});
        ASBUILT_ASSIGN_OR_RETURN(auto blob, EncodeLayerTile(tile));
        std::vector<std::vector<std::uint8_t>> blobs;
        blobs.push_back(std::move(blob));
        ASBUILT_RETURN_IF_ERROR(writer->Put(coord, std::move(blobs), points->size()));
      }
      if (options.progress) options.progress(++finished, report.tiles);
    }
  }
  ASBUILT_RETURN_IF_ERROR(writer->Finish());
  return report;
}

}  // namespace asbuilt
