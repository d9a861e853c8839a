// HaloTiles: the tiles a visitor with a halo sees around a tile.
//
// Owns: the halo set of a tile — grid geometry only, no storage.
// Thread-safety: a pure function.
#pragma once

#include <vector>

#include "index/tile_grid.hpp"

namespace asbuilt {

// The tiles whose cells lie within one tile size (T cells) of `tile` in every direction, with the
// azimuth wrap when the grid wraps; `tile` itself first, the others in row-major order. With a
// full-size last tile column these are the 8 TileGrid::Neighbour tiles; when the last column of
// a wrapping grid is narrower than T, the column before it is included too, so a window of up to
// T cells never depends on the tile size. Halo 0 gives `tile` alone.
std::vector<TileCoord> HaloTiles(const TileGrid& grid, TileCoord tile, int halo);

}  // namespace asbuilt
