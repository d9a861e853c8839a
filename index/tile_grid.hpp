// TileGrid: how a scan's columns × rows cell lattice is cut into T × T tiles, and which tiles
// neighbour each other (the azimuth wrap included when the scan spans a full turn).
//
// Owns: cell ↔ (tile, cell-in-tile) mapping and the 8-neighbourhood used by halos and by the grid
// mesh's cross-tile references (neighbour codes 0..7, see NeighbourOffset).
// Thread-safety: immutable value type.
#pragma once

#include <array>
#include <cstdint>
#include <optional>

#include "storage/status.hpp"

namespace asbuilt {

struct TileCoord {
  std::uint16_t row = 0;
  std::uint16_t col = 0;
  friend bool operator==(const TileCoord&, const TileCoord&) = default;
};

struct CellCoord {
  std::uint32_t column = 0;  // azimuth direction
  std::uint32_t row = 0;     // zenith direction
  friend bool operator==(const CellCoord&, const CellCoord&) = default;
};

// Neighbour codes, row-major around the centre: 0 = (-1,-1), 1 = (-1,0), 2 = (-1,+1), 3 = (0,-1),
// 4 = (0,+1), 5 = (+1,-1), 6 = (+1,0), 7 = (+1,+1) as (row, column) offsets.
struct NeighbourOffset {
  int d_row;
  int d_col;
};
inline constexpr std::array<NeighbourOffset, 8> kNeighbourOffsets = {
    {{-1, -1}, {-1, 0}, {-1, 1}, {0, -1}, {0, 1}, {1, -1}, {1, 0}, {1, 1}}};

class TileGrid {
 public:
  // Fails with kInvalidArgument when a dimension is zero, tile_size is not in [4, 4096], or the
  // grid would need more than 65535 tiles along an axis.
  static Result<TileGrid> Create(std::uint32_t columns, std::uint32_t rows, std::uint32_t tile_size,
                                 bool azimuth_wraps);

  std::uint32_t columns() const { return columns_; }
  std::uint32_t rows() const { return rows_; }
  std::uint32_t tile_size() const { return tile_size_; }
  bool azimuth_wraps() const { return azimuth_wraps_; }
  std::uint16_t tile_rows() const { return tile_rows_; }
  std::uint16_t tile_cols() const { return tile_cols_; }
  std::uint32_t tile_count() const { return std::uint32_t{tile_rows_} * tile_cols_; }

  // REQUIRES: cell inside the grid.
  TileCoord TileOf(CellCoord cell) const;
  // Index of the cell inside its tile, row-major over the tile's own width.
  std::uint32_t CellIndexInTile(CellCoord cell) const;
  // Cells actually covered by a tile (border tiles may be narrower/shorter than T).
  std::uint32_t TileWidth(TileCoord tile) const;
  std::uint32_t TileHeight(TileCoord tile) const;
  CellCoord FirstCell(TileCoord tile) const;
  // REQUIRES: index < TileWidth*TileHeight.
  CellCoord CellAt(TileCoord tile, std::uint32_t index_in_tile) const;

  // The neighbour in direction `code` (0..7), or none past the zenith edges, or past the azimuth
  // edges of a scan that does not wrap. With a wrap and a single tile column, a tile is its own
  // east/west neighbour.
  std::optional<TileCoord> Neighbour(TileCoord tile, int code) const;

 private:
  std::uint32_t columns_ = 0, rows_ = 0, tile_size_ = 0;
  std::uint16_t tile_rows_ = 0, tile_cols_ = 0;
  bool azimuth_wraps_ = false;
};

}  // namespace asbuilt
