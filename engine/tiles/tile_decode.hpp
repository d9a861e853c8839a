// Checked decoding of stored tiles: the blob's own checks (size bound, checksum, structure, in
// storage/) plus that the tile holds what its key says — its header names that key, it covers
// the cells the grid gives that position, and a value tile holds one value per point of the
// point tile at the same position. The one place these checks are written: ScanReader decodes
// through it, and so do callers that fetch blobs on one thread and decode them on many.
//
// Owns: the checks and their messages ("scan 1 layer 0 tile (2, 3): holds the content of ...").
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/layer_tile.hpp"
#include "storage/mesh_tile.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"

namespace asbuilt {

// Ok when `header` (decoded from the tile stored under `key`) names `key` and the grid's size of
// that tile; else kCorruption saying what it holds instead (without naming `key`: callers add it).
Status CheckTilePlacement(const TileKey& key, const TileHeader& header, const TileGrid& grid);

// The point tile stored under `key`. kCorruption naming the key when it does not decode or is
// misplaced.
Result<PointTile> DecodePointsAt(std::span<const std::uint8_t> blob, const TileKey& key,
                                 const TileGrid& grid);
// The value tile stored under `key`, which must hold `points` values (the point count of the
// point tile at its position). kCorruption naming the key otherwise.
Result<LayerTile> DecodeValuesAt(std::span<const std::uint8_t> blob, const TileKey& key,
                                 const TileGrid& grid, std::uint32_t points);
// The same without the point count, for a reader that does not hold the point tile (a stream of
// one layer's tiles): the placement alone is checked.
Result<LayerTile> DecodeValuesAt(std::span<const std::uint8_t> blob, const TileKey& key,
                                 const TileGrid& grid);
// The mesh tile stored under `key`. kCorruption naming the key when it does not decode or is
// misplaced.
Result<MeshTile> DecodeMeshAt(std::span<const std::uint8_t> blob, const TileKey& key,
                              const TileGrid& grid);

// The values of channel `name` of `tile` when it is float32 with `components` per point (point-
// major, count × components); kCorruption naming the tile's key and the channel otherwise.
// The `attributes` layer tile's values packed per point in the order of `attributes` (each
// value's bytes, type bytes × components, no padding) into `records`. kCorruption naming the
// attribute when the tile lacks it or holds it with another type or component count.
Status PackAttributes(const LayerTile& tile, const std::vector<ScanAttribute>& attributes,
                      std::vector<std::uint8_t>& records);

Result<const std::vector<float>*> FloatChannel(const LayerTile& tile, std::string_view name,
                                               int components);
// The same for a uint32 channel.
Result<const std::vector<std::uint32_t>*> Uint32Channel(const LayerTile& tile,
                                                        std::string_view name, int components);
// The same for a uint8 channel (flags).
Result<const std::vector<std::uint8_t>*> Uint8Channel(const LayerTile& tile, std::string_view name,
                                                      int components);

}  // namespace asbuilt
