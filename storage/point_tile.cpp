#include "storage/point_tile.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>
#include <string>

#include "storage/capnp_support.hpp"

namespace asbuilt {

using capnp_support::GetColumn;
using capnp_support::SetColumn;

std::size_t PointTile::MemoryBytes() const {
  return sizeof(PointTile) + cells.capacity() * 4 +
         (x.capacity() + y.capacity() + z.capacity()) * 4 + intensity.capacity() * 2 +
         flags.capacity() + rgb.capacity() + range.capacity() * 4;
}

Status PointTile::Validate() const {
  const std::size_t n = cells.size();
  if (!(quantum > 0)) return Status::InvalidArgument("point tile quantum must be positive");
  if (x.size() != n || y.size() != n || z.size() != n || intensity.size() != n || flags.size() != n)
    return Status::InvalidArgument("point tile columns differ in length");
  if (!rgb.empty() && rgb.size() != 3 * n)
    return Status::InvalidArgument("point tile rgb column is not 3 bytes per point");
  if (!range.empty() && range.size() != n)
    return Status::InvalidArgument("point tile range column length differs");
  const std::uint64_t capacity = std::uint64_t{header.width} * header.height;
  // Non-descending cells end below capacity iff the last one does; check the order without
  // branches first (this runs on every decoded tile) and look for the culprit only on failure.
  bool ascending = true;
  for (std::size_t i = 1; i < n; ++i)
    ascending &= cells[i] >= cells[i - 1];
  if (ascending && (n == 0 || cells[n - 1] < capacity)) return Status::Ok();
  for (std::size_t i = 0; i < n; ++i) {
    if (cells[i] >= capacity)
      return Status::InvalidArgument("point tile cell " + std::to_string(cells[i]) +
                                     " is outside its " + std::to_string(header.width) + " x " +
                                     std::to_string(header.height) + " cells");
    if (i > 0 && cells[i] < cells[i - 1])
      return Status::InvalidArgument("point tile cells descend at point " + std::to_string(i));
  }
  return Status::Ok();
}

Status AppendPoint(PointTile& tile, const std::int64_t q[3], std::uint32_t cell,
                   std::uint16_t intensity, const std::uint8_t* rgb) {
  if (tile.cells.empty()) tile.origin = {q[0], q[1], q[2]};
  const std::int64_t d[3] = {q[0] - tile.origin[0], q[1] - tile.origin[1], q[2] - tile.origin[2]};
  constexpr std::int64_t kMax = std::numeric_limits<std::int32_t>::max();
  if (std::max({std::abs(d[0]), std::abs(d[1]), std::abs(d[2])}) > kMax)
    return Status::BadInput("points of one tile lie more than " +
                            std::to_string(static_cast<double>(kMax) * tile.quantum) +
                            " m apart; use a coarser --quantum");
  tile.cells.push_back(cell);
  tile.x.push_back(static_cast<std::int32_t>(d[0]));
  tile.y.push_back(static_cast<std::int32_t>(d[1]));
  tile.z.push_back(static_cast<std::int32_t>(d[2]));
  tile.intensity.push_back(intensity);
  tile.flags.push_back(0);
  if (rgb) tile.rgb.insert(tile.rgb.end(), rgb, rgb + 3);
  return Status::Ok();
}

Result<std::vector<std::uint8_t>> EncodePointTile(const PointTile& tile,
                                                  const PointCodecOptions& options) {
  ASBUILT_RETURN_IF_ERROR(tile.Validate().WithContext(DescribeTileKey(tile.header.key)));
  ::capnp::MallocMessageBuilder message;
  auto root = message.initRoot<schema::PointTile>();
  capnp_support::SetTileHeader(root.initHeader(), tile.header);
  root.setCount(static_cast<std::uint32_t>(tile.size()));
  root.setQuantum(tile.quantum);
  root.setOriginX(tile.origin[0]);
  root.setOriginY(tile.origin[1]);
  root.setOriginZ(tile.origin[2]);
  SetColumn(root.initCells(), tile.cells, options.cell_coding);
  SetColumn(root.initX(), tile.x, options.xyz_coding);
  SetColumn(root.initY(), tile.y, options.xyz_coding);
  SetColumn(root.initZ(), tile.z, options.xyz_coding);
  SetColumn(root.initIntensity(), tile.intensity, options.intensity_coding);
  SetColumn(root.initFlags(), tile.flags, ColumnCoding::kRaw);
  SetColumn(root.initRgb(), tile.rgb, ColumnCoding::kShuffle);
  SetColumn(root.initRange(), tile.range, ColumnCoding::kShuffle);
  return capnp_support::EncodeMessage(message, options.zstd_level);
}

Result<PointTile> DecodePointTile(std::span<const std::uint8_t> blob, std::uint64_t max_raw_bytes) {
  // The decompressed message is only read while copying the columns out, so one buffer per
  // thread serves every decode (no allocation, zero fill or page faults per tile).
  thread_local capnp_support::DecodedMessage message;
  ASBUILT_RETURN_IF_ERROR(capnp_support::DecodeMessage(blob, max_raw_bytes, message));
  PointTile tile;
  try {
    const auto root = message.reader->getRoot<schema::PointTile>();
    // Walks the whole message once under the nesting and traversal limits, so a hostile message
    // (deep nesting, pointers out of range) fails here in bounded time.
    (void)root.totalSize();
    tile.header = capnp_support::GetTileHeader(root.getHeader());
    tile.quantum = root.getQuantum();
    tile.origin = {root.getOriginX(), root.getOriginY(), root.getOriginZ()};
    if (tile.header.width == 0 || tile.header.height == 0 || tile.header.width > 4096 ||
        tile.header.height > 4096)
      return Status::Corruption("point tile of " + std::to_string(tile.header.width) + " x " +
                                std::to_string(tile.header.height) + " cells is not a valid tile");
    // A cell may hold several points, so the count is not bounded by the cells: each column's
    // data must hold exactly `count` values, and the data lies inside the bounded message.
    const std::size_t n = root.getCount();
    ASBUILT_RETURN_IF_ERROR(GetColumn(root.getCells(), n, "cells", tile.cells));
    ASBUILT_RETURN_IF_ERROR(GetColumn(root.getX(), n, "x", tile.x));
    ASBUILT_RETURN_IF_ERROR(GetColumn(root.getY(), n, "y", tile.y));
    ASBUILT_RETURN_IF_ERROR(GetColumn(root.getZ(), n, "z", tile.z));
    ASBUILT_RETURN_IF_ERROR(GetColumn(root.getIntensity(), n, "intensity", tile.intensity));
    ASBUILT_RETURN_IF_ERROR(GetColumn(root.getFlags(), n, "flags", tile.flags));
    ASBUILT_RETURN_IF_ERROR(GetColumn(root.getRgb(), SIZE_MAX, "rgb", tile.rgb));
    ASBUILT_RETURN_IF_ERROR(GetColumn(root.getRange(), SIZE_MAX, "range", tile.range));
  } catch (const kj::Exception& e) {
    return Status::Corruption(std::string("malformed point tile: ") + e.getDescription().cStr());
  }
  if (Status valid = tile.Validate(); !valid.ok()) return Status::Corruption(valid.message());
  return tile;
}

}  // namespace asbuilt
