#include "engine/tiles/decoded_points.hpp"

namespace asbuilt {

DecodedPoints::DecodedPoints(PointTile tile) : tile_(std::move(tile)) {
  index_.assign(std::size_t{tile_.header.width} * tile_.header.height, -1);
  for (std::size_t i = 0; i < tile_.size(); ++i)
    index_[tile_.cells[i]] = static_cast<std::int32_t>(i);
}

std::size_t DecodedPoints::MemoryBytes() const {
  return tile_.MemoryBytes() + index_.capacity() * sizeof(std::int32_t) + sizeof(*this);
}

}  // namespace asbuilt
