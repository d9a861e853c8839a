// MeshTile: the triangles of one tile of a scan's mesh layer (the grid mesh format of seed 000
// §4.2), in memory and in the archive.
//
// Owns: the C++ form of the schema's `MeshTile` (storage/schema/tiles.capnp), its two encodings,
// their ownership rules, validation and codec (Cap'n Proto inside a BlobCodec frame).
// Vertices are the points of the PointTile of the same key (vertex id = index in that tile), so a
// mesh tile holds connectivity only. Two encodings:
//  - kLattice (scans with a lattice): the lattice already says which cells neighbour which, so a
//    tile stores one code byte per cell for the quad (c, r)–(c+1, r+1) whose top-left corner TL is
//    the cell: which diagonal splits it and which of its two triangles exist. A quad whose TL has
//    no return can hold only the triangle (TR, BL, BR); it is stored at the TR cell (bit kLone), so
//    every triangle is owned by a tile that holds one of its vertices. Ownership: the tile of TL,
//    or of TR when TL has no return. In the seed's explicit form a regular mesh needs ~20 B per
//    vertex; this form needs one byte per cell before Zstd (a few hundredths after).
//  - kExplicit (any triangulation, e.g. the Delaunay triangulation of a binned cloud): three
//    packed corner references per triangle, each a vertex id in this tile or in one of the 8
//    neighbours (code 0..7 of index/tile_grid.hpp, the azimuth wrap included). Ownership: the
//    tile of the corner with the smallest global cell index (row · columns + column).
// Decoding treats the blob as untrusted (see DecodeMeshTile); that the ids exist in the point
// tiles is checked where they are resolved (engine/mesh/mesh_view.hpp).
// Thread-safety: value type; the codec functions are reentrant.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "storage/blob_codec.hpp"
#include "storage/point_tile.hpp"
#include "storage/status.hpp"

namespace asbuilt {

enum class MeshEncoding : std::uint8_t { kLattice = 0, kExplicit = 1 };

// Bits of a lattice quad code.
namespace mesh_quad {
inline constexpr std::uint8_t kDiagonal = 1;  // split along TR–BL (else along TL–BR)
inline constexpr std::uint8_t kFirst = 2;     // the first triangle of the split exists
inline constexpr std::uint8_t kSecond = 4;    // the second triangle exists
inline constexpr std::uint8_t kLone = 8;      // at a TR cell: (TR, BL, BR) of the quad to its left
inline constexpr std::uint8_t kAllBits = 15;
}  // namespace mesh_quad

// Corners of a lattice quad: TL = (c, r), TR = (c + 1, r), BL = (c, r + 1), BR = (c + 1, r + 1),
// columns wrapping with the azimuth.
enum QuadCorner : std::uint8_t { kTopLeft = 0, kTopRight = 1, kBottomLeft = 2, kBottomRight = 3 };

// Triangle `which` (0 = first, 1 = second) of a quad split along TL–BR (`diagonal` false) or
// TR–BL (true), as quad corners. All four (and the lone triangle, which is (TR, BL, BR) = the
// second of the TR–BL split) wind the same way: counter-clockwise seen from the scanner, so
// their normals face it.
std::array<QuadCorner, 3> QuadTriangle(bool diagonal, int which);

// Explicit corner references.
inline constexpr std::uint32_t kOwnTileCode = 8;
inline constexpr std::uint32_t kMaxCornerId = (1u << 28) - 1;
inline std::uint32_t PackMeshCorner(std::uint32_t tile_code, std::uint32_t id) {
  return (tile_code << 28) | id;
}
inline std::uint32_t MeshCornerTile(std::uint32_t corner) {
  return corner >> 28;
}
inline std::uint32_t MeshCornerId(std::uint32_t corner) {
  return corner & kMaxCornerId;
}

struct MeshTile {
  TileHeader header;
  std::uint32_t vertex_count = 0;  // points of the PointTile of the same tile
  MeshEncoding encoding = MeshEncoding::kLattice;
  std::vector<std::uint8_t> quads;     // kLattice: width × height codes, row-major
  std::vector<std::uint32_t> corners;  // kExplicit: 3 per triangle

  // Triangles owned by the tile: set bits kFirst, kSecond, kLone of every code, or corners / 3.
  std::uint32_t TriangleCount() const;
  std::size_t MemoryBytes() const;
  // vertex_count within kMaxTilePoints; kLattice: width × height codes using only mesh_quad::kAllBits and
  // no corners; kExplicit: no codes, a multiple of 3 corners with tile codes 0..8 and no
  // triangle repeating a corner.
  Status Validate() const;
};

struct MeshCodecOptions {
  int zstd_level = kTileZstdLevel;
};

// Fails with kInvalidArgument when the tile does not Validate().
Result<std::vector<std::uint8_t>> EncodeMeshTile(const MeshTile& tile,
                                                 const MeshCodecOptions& options = {});

// Decodes an untrusted blob: BlobCodec checks (size bound, checksum), then the Cap'n Proto message
// under a traversal limit proportional to its size and a nesting limit of 16, then the header
// bounds, the encoding, the column widths and lengths, the stored triangle count against the
// codes, and Validate(). Any failure is kCorruption naming what is wrong.
Result<MeshTile> DecodeMeshTile(std::span<const std::uint8_t> blob,
                                std::uint64_t max_raw_bytes = kDefaultMaxRawBytes);

}  // namespace asbuilt
