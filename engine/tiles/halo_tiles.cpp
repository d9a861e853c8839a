#include "engine/tiles/halo_tiles.hpp"

#include <algorithm>

namespace asbuilt {

std::vector<TileCoord> HaloTiles(const TileGrid& grid, TileCoord tile, int halo) {
  std::vector<TileCoord> tiles{tile};
  if (halo <= 0) return tiles;
  const std::int64_t t = grid.tile_size();
  const CellCoord first = grid.FirstCell(tile);
  const std::int64_t row_begin = std::max<std::int64_t>(0, std::int64_t{first.row} - t);
  const std::int64_t row_end =
      std::min<std::int64_t>(grid.rows(), std::int64_t{first.row} + grid.TileHeight(tile) + t);
  const std::int64_t columns = grid.columns();
  std::vector<std::uint16_t> tile_cols;
  const std::int64_t col_begin = std::int64_t{first.column} - t;
  const std::int64_t col_end = std::int64_t{first.column} + grid.TileWidth(tile) + t;
  for (std::int64_t c = col_begin; c < col_end; ++c) {
    std::int64_t column = c;
    if (column < 0 || column >= columns) {
      if (!grid.azimuth_wraps()) continue;
      column = ((column % columns) + columns) % columns;
    }
    const auto tile_col = static_cast<std::uint16_t>(column / t);
    if (std::find(tile_cols.begin(), tile_cols.end(), tile_col) == tile_cols.end())
      tile_cols.push_back(tile_col);
  }
  std::sort(tile_cols.begin(), tile_cols.end());
  for (std::int64_t r = row_begin / t; r <= (row_end - 1) / t; ++r)
    for (std::uint16_t c : tile_cols) {
      const TileCoord coord{static_cast<std::uint16_t>(r), c};
      if (!(coord == tile)) tiles.push_back(coord);
    }
  return tiles;
}

}  // namespace asbuilt
