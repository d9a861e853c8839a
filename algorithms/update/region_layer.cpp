#include "algorithms/update/region_layer.hpp"

#include <map>
#include <memory>

#include "engine/tiles/value_layer_pass.hpp"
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
  ValueLayerTiles tiles;
  std::uint64_t labelled = 0;
  tiles.compute = [&](TileCoord coord,
                      const PointTile& points) -> Result<std::vector<LayerChannel>> {
    std::vector<std::uint32_t> values(points.size(), 0);
    const std::size_t index = std::size_t{coord.row} * grid.tile_cols() + coord.col;
    if (const auto it = by_tile.find(index); it != by_tile.end())
      for (const auto& [id, r] : it->second)
        if (id < values.size()) values[id] = r, ++labelled;
    std::vector<LayerChannel> channels;
    channels.push_back({std::string(kRegionChannel), 1, std::move(values)});
    return channels;
  };
  ValueLayerPassOptions pass;
  pass.task = "segment";
  pass.memory_bytes = options.memory_bytes;
  pass.cancel = options.cancel;
  pass.progress = options.progress;
  ASBUILT_ASSIGN_OR_RETURN(const ValueLayerPassReport written,
                           WriteValueLayer(store, scan,
                                           {std::string(kRegionsLayer), LayerKind::kValues,
                                            std::string(kRegionsProducer), options.parameters},
                                           tiles, pass));
  RegionLayerReport report;
  report.tiles = written.tiles;
  report.tiles_resumed = written.tiles_resumed;
  report.points = written.points;
  report.labelled = labelled;
  return report;
}

}  // namespace asbuilt
