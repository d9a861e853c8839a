// DecodedPoints: a decoded point tile with a dense cell → point lookup, the unit in which point
// tiles are cached and shared between readers (the scheduler's halo, MeshView, exports).
//
// Owns: the PointTile and its index table (−1: no return) of each cell's first — nearest — point,
// its lattice point, built once per decode so that a neighbour lookup costs one array access. The
// points stacked behind it in the same cell follow it in the tile (storage/point_tile.hpp).
// Thread-safety: immutable after construction; shared read-only between threads.
#pragma once

#include <cstdint>
#include <vector>

#include "storage/point_tile.hpp"
#include "storage/tile_cache.hpp"

namespace asbuilt {

class DecodedPoints final : public CachedTile {
 public:
  explicit DecodedPoints(PointTile tile);
  const PointTile& tile() const { return tile_; }
  // Index of the lattice (nearest) point of cell `index_in_tile`, or −1.
  // REQUIRES: index_in_tile < width × height.
  std::int32_t PointAt(std::uint32_t index_in_tile) const { return index_[index_in_tile]; }
  // Whether point i is its cell's lattice point (the first of the cell). REQUIRES: i < size.
  bool IsLatticePoint(std::size_t i) const {
    return i == 0 || tile_.cells[i] != tile_.cells[i - 1];
  }
  // One past the last point of point i's cell. REQUIRES: i < size.
  std::size_t CellEnd(std::size_t i) const;
  std::size_t MemoryBytes() const override;

 private:
  PointTile tile_;
  std::vector<std::int32_t> index_;
};

}  // namespace asbuilt
