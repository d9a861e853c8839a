#include "engine/tiles/decoded_points.hpp"

namespace asbuilt {

DecodedPoints::DecodedPoints(PointTile tile) : tile_(std::move(tile)) {
  index_.assign(std::size_t{tile_.header.width} * tile_.header.height, -1);
  // Backwards, so that each cell ends up naming its first point.
  for (std::size_t i = tile_.size(); i-- > 0;)
    index_[tile_.cells[i]] = static_cast<std::int32_t>(i);
}

std::size_t DecodedPoints::CellEnd(std::size_t i) const {
  const std::uint32_t cell = tile_.cells[i];
  while (i < tile_.size() && tile_.cells[i] == cell)
    ++i;
  return i;
}

std::size_t DecodedPoints::MemoryBytes() const {
  return tile_.MemoryBytes() + index_.capacity() * sizeof(std::int32_t) + sizeof(*this);
}

}  // namespace asbuilt
