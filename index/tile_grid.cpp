#include "index/tile_grid.hpp"

#include <algorithm>
#include <cassert>
#include <string>

namespace asbuilt {

Result<TileGrid> TileGrid::Create(std::uint32_t columns, std::uint32_t rows,
                                  std::uint32_t tile_size, bool azimuth_wraps) {
  if (columns == 0 || rows == 0)
    return Status::InvalidArgument("grid of " + std::to_string(columns) + " x " +
                                   std::to_string(rows) + " cells is empty");
  if (tile_size < 4 || tile_size > 4096)
    return Status::InvalidArgument("tile size " + std::to_string(tile_size) +
                                   " is outside [4, 4096]");
  const std::uint64_t tile_cols = (std::uint64_t{columns} + tile_size - 1) / tile_size;
  const std::uint64_t tile_rows = (std::uint64_t{rows} + tile_size - 1) / tile_size;
  if (tile_cols > 65535 || tile_rows > 65535)
    return Status::InvalidArgument(
        "grid needs more than 65535 tiles along an axis; use a larger tile");
  TileGrid grid;
  grid.columns_ = columns;
  grid.rows_ = rows;
  grid.tile_size_ = tile_size;
  grid.tile_cols_ = static_cast<std::uint16_t>(tile_cols);
  grid.tile_rows_ = static_cast<std::uint16_t>(tile_rows);
  grid.azimuth_wraps_ = azimuth_wraps;
  return grid;
}

TileCoord TileGrid::TileOf(CellCoord cell) const {
  assert(cell.column < columns_ && cell.row < rows_);
  return {static_cast<std::uint16_t>(cell.row / tile_size_),
          static_cast<std::uint16_t>(cell.column / tile_size_)};
}

std::uint32_t TileGrid::TileWidth(TileCoord tile) const {
  return std::min(tile_size_, columns_ - std::uint32_t{tile.col} * tile_size_);
}

std::uint32_t TileGrid::TileHeight(TileCoord tile) const {
  return std::min(tile_size_, rows_ - std::uint32_t{tile.row} * tile_size_);
}

CellCoord TileGrid::FirstCell(TileCoord tile) const {
  return {std::uint32_t{tile.col} * tile_size_, std::uint32_t{tile.row} * tile_size_};
}

std::uint32_t TileGrid::CellIndexInTile(CellCoord cell) const {
  const TileCoord tile = TileOf(cell);
  const CellCoord first = FirstCell(tile);
  return (cell.row - first.row) * TileWidth(tile) + (cell.column - first.column);
}

CellCoord TileGrid::CellAt(TileCoord tile, std::uint32_t index_in_tile) const {
  const std::uint32_t width = TileWidth(tile);
  assert(index_in_tile < width * TileHeight(tile));
  const CellCoord first = FirstCell(tile);
  return {first.column + index_in_tile % width, first.row + index_in_tile / width};
}

std::optional<TileCoord> TileGrid::Neighbour(TileCoord tile, int code) const {
  assert(code >= 0 && code < 8);
  const int row = int{tile.row} + kNeighbourOffsets[code].d_row;
  int col = int{tile.col} + kNeighbourOffsets[code].d_col;
  if (row < 0 || row >= tile_rows_) return std::nullopt;
  if (col < 0 || col >= tile_cols_) {
    if (!azimuth_wraps_) return std::nullopt;
    col = (col + tile_cols_) % tile_cols_;
  }
  return TileCoord{static_cast<std::uint16_t>(row), static_cast<std::uint16_t>(col)};
}

}  // namespace asbuilt
