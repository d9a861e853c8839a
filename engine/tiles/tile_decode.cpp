#include "engine/tiles/tile_decode.hpp"

#include <cstring>
#include <string>
#include <variant>

namespace asbuilt {
namespace {

template <typename Tile>
Result<Tile> Placed(Result<Tile> tile, const TileKey& key, const TileGrid& grid) {
  if (!tile.ok()) return tile.status().WithContext(DescribeTileKey(key));
  if (Status placed = CheckTilePlacement(key, tile->header, grid); !placed.ok())
    return placed.WithContext(DescribeTileKey(key));
  return tile;
}

template <typename Element>
Result<const std::vector<Element>*> TypedChannel(const LayerTile& tile, std::string_view name,
                                                 int components, ChannelType type) {
  const LayerChannel* channel = tile.Find(name);
  if (!channel || channel->components != components || channel->type() != type)
    return Status::Corruption(DescribeTileKey(tile.header.key) + " has no " +
                              std::string(ChannelTypeName(type)) + " x " +
                              std::to_string(components) + " channel '" + std::string(name) +
                              "' for its " + std::to_string(tile.count) + " points");
  return &std::get<std::vector<Element>>(channel->values);
}

}  // namespace

Status CheckTilePlacement(const TileKey& key, const TileHeader& header, const TileGrid& grid) {
  if (!(header.key == key))
    return Status::Corruption("tile holds the content of " + DescribeTileKey(header.key));
  const TileCoord coord{key.tile_row, key.tile_col};
  if (key.tile_row >= grid.tile_rows() || key.tile_col >= grid.tile_cols())
    return Status::Corruption("tile lies outside the scan's " + std::to_string(grid.tile_rows()) +
                              " x " + std::to_string(grid.tile_cols()) + " tiles");
  if (header.width != grid.TileWidth(coord) || header.height != grid.TileHeight(coord))
    return Status::Corruption("tile is " + std::to_string(header.width) + " x " +
                              std::to_string(header.height) + " cells, the grid says " +
                              std::to_string(grid.TileWidth(coord)) + " x " +
                              std::to_string(grid.TileHeight(coord)));
  return Status::Ok();
}

Result<PointTile> DecodePointsAt(std::span<const std::uint8_t> blob, const TileKey& key,
                                 const TileGrid& grid) {
  return Placed(DecodePointTile(blob), key, grid);
}

Result<LayerTile> DecodeValuesAt(std::span<const std::uint8_t> blob, const TileKey& key,
                                 const TileGrid& grid, std::uint32_t points) {
  ASBUILT_ASSIGN_OR_RETURN(LayerTile tile, Placed(DecodeLayerTile(blob), key, grid));
  if (tile.count != points)
    return Status::Corruption(DescribeTileKey(key) + " holds " + std::to_string(tile.count) +
                              " values for the " + std::to_string(points) + " points of its tile");
  return tile;
}

Result<LayerTile> DecodeValuesAt(std::span<const std::uint8_t> blob, const TileKey& key,
                                 const TileGrid& grid) {
  return Placed(DecodeLayerTile(blob), key, grid);
}

Result<MeshTile> DecodeMeshAt(std::span<const std::uint8_t> blob, const TileKey& key,
                              const TileGrid& grid) {
  return Placed(DecodeMeshTile(blob), key, grid);
}

Status PackAttributes(const LayerTile& tile, const std::vector<ScanAttribute>& attributes,
                      std::vector<std::uint8_t>& records) {
  std::size_t record = 0;
  for (const ScanAttribute& a : attributes)
    record += ChannelTypeBytes(a.type) * a.components;
  records.assign(record * tile.count, 0);
  std::size_t at = 0;
  for (const ScanAttribute& a : attributes) {
    const LayerChannel* channel = tile.Find(a.name);
    if (!channel || channel->type() != a.type || channel->components != a.components)
      return Status::Corruption(DescribeTileKey(tile.header.key) + ": attribute '" + a.name +
                                "' (" + std::string(ChannelTypeName(a.type)) + " x" +
                                std::to_string(a.components) + ") is " +
                                (channel ? "of another type" : "missing"));
    const std::size_t bytes = ChannelTypeBytes(a.type) * a.components;
    std::visit(
        [&](const auto& values) {
          const auto* from = reinterpret_cast<const std::uint8_t*>(values.data());
          for (std::size_t i = 0; i < tile.count; ++i)
            std::memcpy(&records[i * record + at], from + i * bytes, bytes);
        },
        channel->values);
    at += bytes;
  }
  return Status::Ok();
}

Result<const std::vector<float>*> FloatChannel(const LayerTile& tile, std::string_view name,
                                               int components) {
  return TypedChannel<float>(tile, name, components, ChannelType::kFloat32);
}

Result<const std::vector<std::uint32_t>*> Uint32Channel(const LayerTile& tile,
                                                        std::string_view name, int components) {
  return TypedChannel<std::uint32_t>(tile, name, components, ChannelType::kUint32);
}

Result<const std::vector<std::uint8_t>*> Uint8Channel(const LayerTile& tile, std::string_view name,
                                                      int components) {
  return TypedChannel<std::uint8_t>(tile, name, components, ChannelType::kUint8);
}

}  // namespace asbuilt
