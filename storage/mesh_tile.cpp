#include "storage/mesh_tile.hpp"

#include <bit>
#include <string>

#include "storage/capnp_support.hpp"

namespace asbuilt {
namespace {

std::string CellsText(const TileHeader& header) {
  return std::to_string(header.width) + " x " + std::to_string(header.height) + " cells";
}

}  // namespace

std::array<QuadCorner, 3> QuadTriangle(bool diagonal, int which) {
  // Counter-clockwise in (column, row) image coordinates, which is counter-clockwise seen from
  // the scanner (columns run with azimuth, rows down the zenith): normals face the scanner.
  if (!diagonal)
    return which == 0 ? std::array{kTopLeft, kBottomRight, kBottomLeft}
                      : std::array{kTopLeft, kTopRight, kBottomRight};
  return which == 0 ? std::array{kTopLeft, kTopRight, kBottomLeft}
                    : std::array{kTopRight, kBottomRight, kBottomLeft};
}

std::uint32_t MeshTile::TriangleCount() const {
  if (encoding == MeshEncoding::kExplicit) return static_cast<std::uint32_t>(corners.size() / 3);
  std::uint32_t count = 0;
  for (const std::uint8_t code : quads)
    count += static_cast<std::uint32_t>(std::popcount(static_cast<unsigned>(code & 14u)));
  return count;
}

std::size_t MeshTile::MemoryBytes() const {
  return sizeof(MeshTile) + quads.capacity() + corners.capacity() * sizeof(std::uint32_t);
}

Status MeshTile::Validate() const {
  const std::uint64_t cells = std::uint64_t{header.width} * header.height;
  if (vertex_count > kMaxTilePoints)  // vertices are the tile's points, several to a cell
    return Status::InvalidArgument("mesh tile has " + std::to_string(vertex_count) +
                                   " vertices, more than a tile may");
  if (encoding == MeshEncoding::kLattice) {
    if (!corners.empty())
      return Status::InvalidArgument("lattice mesh tile holds explicit corners");
    if (quads.size() != cells)
      return Status::InvalidArgument("lattice mesh tile holds " + std::to_string(quads.size()) +
                                     " quad codes for " + CellsText(header));
    for (std::size_t i = 0; i < quads.size(); ++i)
      if (quads[i] & ~mesh_quad::kAllBits)
        return Status::InvalidArgument("quad code " + std::to_string(quads[i]) + " at cell " +
                                       std::to_string(i) + " has unknown bits");
    return Status::Ok();
  }
  if (encoding != MeshEncoding::kExplicit)
    return Status::InvalidArgument("mesh tile has an unknown encoding");
  if (!quads.empty()) return Status::InvalidArgument("explicit mesh tile holds quad codes");
  if (corners.size() % 3 != 0)
    return Status::InvalidArgument("explicit mesh tile holds " + std::to_string(corners.size()) +
                                   " corners, not a multiple of 3");
  for (std::size_t t = 0; t < corners.size(); t += 3) {
    for (std::size_t k = 0; k < 3; ++k)
      if (MeshCornerTile(corners[t + k]) > kOwnTileCode)
        return Status::InvalidArgument("triangle " + std::to_string(t / 3) +
                                       " refers to tile code " +
                                       std::to_string(MeshCornerTile(corners[t + k])));
    if (corners[t] == corners[t + 1] || corners[t] == corners[t + 2] ||
        corners[t + 1] == corners[t + 2])
      return Status::InvalidArgument("triangle " + std::to_string(t / 3) + " repeats a vertex");
  }
  return Status::Ok();
}

Result<std::vector<std::uint8_t>> EncodeMeshTile(const MeshTile& tile,
                                                 const MeshCodecOptions& options) {
  ASBUILT_RETURN_IF_ERROR(tile.Validate().WithContext(DescribeTileKey(tile.header.key)));
  ::capnp::MallocMessageBuilder message;
  auto root = message.initRoot<schema::MeshTile>();
  capnp_support::SetTileHeader(root.initHeader(), tile.header);
  root.setVertexCount(tile.vertex_count);
  root.setTriangleCount(tile.TriangleCount());
  root.setEncoding(tile.encoding == MeshEncoding::kLattice ? schema::MeshEncoding::LATTICE
                                                           : schema::MeshEncoding::EXPLICIT);
  // Codes repeat in long runs (whole surfaces split the same way): raw bytes suit Zstd best.
  capnp_support::SetColumn(root.initQuads(), tile.quads, ColumnCoding::kRaw);
  capnp_support::SetColumn(root.initCorners(), tile.corners, ColumnCoding::kShuffle);
  return capnp_support::EncodeMessage(message, options.zstd_level);
}

Result<MeshTile> DecodeMeshTile(std::span<const std::uint8_t> blob, std::uint64_t max_raw_bytes) {
  capnp_support::DecodedMessage message;
  ASBUILT_RETURN_IF_ERROR(capnp_support::DecodeMessage(blob, max_raw_bytes, message));
  MeshTile tile;
  try {
    const auto root = message.reader->getRoot<schema::MeshTile>();
    (void)root.totalSize();  // one walk under the traversal and nesting limits
    tile.header = capnp_support::GetTileHeader(root.getHeader());
    if (tile.header.width == 0 || tile.header.height == 0 || tile.header.width > 4096 ||
        tile.header.height > 4096)
      return Status::Corruption("mesh tile of " + CellsText(tile.header) + " is not a valid tile");
    tile.vertex_count = root.getVertexCount();
    const auto encoding = root.getEncoding();
    if (encoding == schema::MeshEncoding::LATTICE) {
      tile.encoding = MeshEncoding::kLattice;
    } else if (encoding == schema::MeshEncoding::EXPLICIT) {
      tile.encoding = MeshEncoding::kExplicit;
    } else {
      return Status::Corruption("mesh tile has unknown encoding " +
                                std::to_string(static_cast<unsigned>(encoding)));
    }
    ASBUILT_RETURN_IF_ERROR(
        capnp_support::GetColumn(root.getQuads(), SIZE_MAX, "quads", tile.quads));
    ASBUILT_RETURN_IF_ERROR(
        capnp_support::GetColumn(root.getCorners(), SIZE_MAX, "corners", tile.corners));
    if (Status valid = tile.Validate(); !valid.ok()) return Status::Corruption(valid.message());
    if (root.getTriangleCount() != tile.TriangleCount())
      return Status::Corruption("mesh tile declares " + std::to_string(root.getTriangleCount()) +
                                " triangles and holds " + std::to_string(tile.TriangleCount()));
  } catch (const kj::Exception& e) {
    return Status::Corruption(std::string("malformed mesh tile: ") + e.getDescription().cStr());
  }
  return tile;
}

}  // namespace asbuilt
