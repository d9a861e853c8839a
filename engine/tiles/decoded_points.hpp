// DecodedPoints: a decoded point tile with a dense cell → point lookup, the unit in which point
// tiles are cached and shared between readers (the scheduler's halo, MeshView, exports).
//
// Owns: the PointTile and its index table (−1: no return), built once per decode so that a
// neighbour lookup costs one array access.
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
  // Index of the point in cell `index_in_tile`, or −1. REQUIRES: index_in_tile < width × height.
  std::int32_t PointAt(std::uint32_t index_in_tile) const { return index_[index_in_tile]; }
  std::size_t MemoryBytes() const override;

 private:
  PointTile tile_;
  std::vector<std::int32_t> index_;
};

}  // namespace asbuilt
