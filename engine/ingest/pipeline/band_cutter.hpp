// CutTiles: a band of finished cells (cell_band.hpp) cut into PointTiles, the one place where
// cells become tiles for every ingest path (PTX, organized PCD and indexed E57 lattices, binned
// clouds).
//
// Owns: the tile layout of stored points (per tile the cells in row-major order, coordinates as
// 32-bit offsets from the tile's first point, 16-bit intensity, colour when the scan has it, flags
// 0), the tiles of the `attributes` layer (one LayerTile per point tile, its points' attribute
// records in the same order, one channel per field of the scan's AttributeLayout) and the scan
// statistics of what is stored (counted from the stored values, so they agree with what export
// returns).
// Thread-safety: reentrant; bands are only read.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/ingest/formats/point_attributes.hpp"
#include "engine/ingest/pipeline/cell_band.hpp"
#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {

struct TileCut {
  std::uint32_t scan_id = 0;
  std::uint32_t tile_size = 64;
  double quantum = 1e-4;
  std::array<double, 16> pose{};  // world ← scanner, for the world box
  // Tiles whose cells are all empty are left out (readers treat a missing tile as empty), except
  // for PTX, whose archives have always held them.
  bool keep_empty_tiles = false;
  // The scan's attributes (the band's records are laid out so); none: no attribute tiles.
  AttributeLayout attributes;
};

// Appends the tiles of columns [column_begin, column_end) of `band` (tile-aligned, inside the
// band; all its rows) to `tiles`, and their points to `stats` (points, bounding boxes in the
// scanner frame and in the world frame of the pose, intensity range). kBadInput when the points of
// one tile lie too far apart for 32-bit offsets at the quantum. With attributes, each point
// tile's attribute tile goes to `attribute_tiles` (REQUIRED then), in the same order.
Status CutTiles(const CellBand& band, std::uint32_t column_begin, std::uint32_t column_end,
                const TileCut& cut, ScanStats& stats, std::vector<PointTile>& tiles,
                std::vector<LayerTile>* attribute_tiles = nullptr);

}  // namespace asbuilt
