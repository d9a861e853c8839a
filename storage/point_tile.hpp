// PointTile: the points of one T × T tile of a scan grid, in memory and in the archive.
//
// Owns: the decoded structure-of-arrays form, its validation, and its encoding to and from a
// stored blob (Cap'n Proto `PointTile` of storage/schema/tiles.capnp inside a BlobCodec frame).
// Coordinates are integers in quanta (the archive's coordinate step, 0.1 mm by default) relative
// to the tile origin, in the scanner frame. Only cells with a return are stored; a cell may hold
// several points (a binned cloud's points that share a direction cell, an E57's other returns):
// they are consecutive, the nearest to the scanner first. The lattice algorithms read a cell's
// first point (its lattice point); exports, queries and counts read them all. Why this layout and
// not an overflow column: storage/README.md.
// Decoding treats the blob as untrusted (see DecodePointTile).
// Thread-safety: value type; the codec functions are reentrant.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "storage/blob_codec.hpp"
#include "storage/column_coding.hpp"
#include "storage/status.hpp"
#include "storage/tile_key.hpp"

namespace asbuilt {

// Per-point flag bits (PointTile::flags).
enum PointFlag : std::uint8_t {
  kFlagOutlier = 1 << 0,
  kFlagMixedPixel = 1 << 1,
  kFlagInterpolated = 1 << 2,
};

// A cell may hold several points, so a tile's point count is not bounded by its cells; this bound
// keeps a hostile count (of a layer or mesh tile, whose count sizes no column of its own) sane.
inline constexpr std::uint64_t kMaxTilePoints = std::uint64_t{1} << 26;

struct TileHeader {
  TileKey key;
  std::uint16_t width = 0;  // cells covered by the tile
  std::uint16_t height = 0;
};

struct PointTile {
  TileHeader header;
  double quantum = 1e-4;
  std::array<std::int64_t, 3> origin{};  // quanta
  std::vector<std::uint32_t> cells;      // index within the tile, row-major, non-descending
  std::vector<std::int32_t> x, y, z;     // quanta relative to origin
  std::vector<std::uint16_t> intensity;  // 0..65535 ↔ 0..1
  std::vector<std::uint8_t> flags;
  std::vector<std::uint8_t> rgb;  // empty, or 3 per point
  std::vector<float> range;       // empty (range = |xyz|), or 1 per point

  std::size_t size() const { return cells.size(); }
  // Scanner-frame coordinate of point i in metres.
  std::array<double, 3> Position(std::size_t i) const {
    return {static_cast<double>(origin[0] + x[i]) * quantum,
            static_cast<double>(origin[1] + y[i]) * quantum,
            static_cast<double>(origin[2] + z[i]) * quantum};
  }
  std::size_t MemoryBytes() const;
  // Columns agree in length, cells do not descend and lie inside width × height, quantum > 0.
  Status Validate() const;
};

// Appends a point given in absolute quanta (scanner frame) at `cell` of the tile; the first point
// appended fixes the tile origin. `rgb` is 3 bytes or null (a tile without colour). Flags start 0.
// REQUIRES: cells appended in non-descending order, a cell's nearest point first. kBadInput when
// the point lies too far from the origin for 32-bit offsets at the tile's quantum.
Status AppendPoint(PointTile& tile, const std::int64_t q[3], std::uint32_t cell,
                   std::uint16_t intensity, const std::uint8_t* rgb);

struct PointCodecOptions {
  int zstd_level = kTileZstdLevel;
  ColumnCoding cell_coding = ColumnCoding::kDeltaZigzagShuffle;
  ColumnCoding xyz_coding = ColumnCoding::kDeltaZigzagShuffle;
  ColumnCoding intensity_coding = ColumnCoding::kDeltaZigzagShuffle;
};

// Fails with kInvalidArgument when the tile does not Validate().
Result<std::vector<std::uint8_t>> EncodePointTile(const PointTile& tile,
                                                  const PointCodecOptions& options = {});

// Decodes an untrusted blob: BlobCodec checks (size bound, checksum), then the Cap'n Proto message
// under a traversal limit proportional to its size and a nesting limit of 16, then every column's
// length and the tile's Validate(). Any failure is kCorruption naming what is wrong.
Result<PointTile> DecodePointTile(std::span<const std::uint8_t> blob,
                                  std::uint64_t max_raw_bytes = kDefaultMaxRawBytes);

}  // namespace asbuilt
