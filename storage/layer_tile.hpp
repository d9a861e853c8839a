// LayerTile: derived per-point values of one tile (smoothed coordinates, normals + confidence,
// labels, distances ...), in memory and in the archive.
//
// Owns: the C++ form of the schema's `LayerTile` (storage/schema/tiles.capnp): named channels of
// one element type with `components` values per point, in the point order of the tile's
// PointTile, plus its validation and its codec (Cap'n Proto inside a BlobCodec frame). Decoding
// treats the blob as untrusted (see DecodeLayerTile).
// Thread-safety: value type; the codec functions are reentrant.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "storage/blob_codec.hpp"
#include "storage/point_tile.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// The element type of a channel; the numbering is the schema's ChannelType.
enum class ChannelType : std::uint8_t {
  kFloat32 = 0,
  kFloat64 = 1,
  kInt32 = 2,
  kUint32 = 3,
  kUint16 = 4,
  kUint8 = 5,
  kInt16 = 6,
  kInt8 = 7,
  kInt64 = 8,
  kUint64 = 9
};
std::string_view ChannelTypeName(ChannelType type);
std::size_t ChannelTypeBytes(ChannelType type);

// The values of a channel, count × components elements, point-major (p0c0 p0c1 ... p1c0 ...).
// The alternative held is the channel's type, in ChannelType order.
using ChannelValues =
    std::variant<std::vector<float>, std::vector<double>, std::vector<std::int32_t>,
                 std::vector<std::uint32_t>, std::vector<std::uint16_t>, std::vector<std::uint8_t>,
                 std::vector<std::int16_t>, std::vector<std::int8_t>, std::vector<std::int64_t>,
                 std::vector<std::uint64_t>>;

struct LayerChannel {
  std::string name;  // "displacement", "normal", "confidence", "flags", ...
  std::uint8_t components = 1;
  ChannelValues values;

  ChannelType type() const { return static_cast<ChannelType>(values.index()); }
  std::size_t size() const;  // elements held (count × components when valid)
};

// Limits shared by Validate() and the decoder, so a hostile tile cannot demand unbounded work.
inline constexpr std::size_t kMaxLayerChannels = 64;
inline constexpr std::size_t kMaxChannelNameBytes = 64;
inline constexpr std::uint8_t kMaxChannelComponents = 16;

struct LayerTile {
  TileHeader header;
  std::uint32_t count = 0;  // points, as in the PointTile of the same tile
  std::vector<LayerChannel> channels;

  // The channel called `name`, or nullptr.
  const LayerChannel* Find(std::string_view name) const;
  std::size_t MemoryBytes() const;
  // Names are non-empty, unique and at most kMaxChannelNameBytes long; at most kMaxLayerChannels
  // channels; components in [1, kMaxChannelComponents]; every channel holds count × components
  // values; count within kMaxTilePoints (a cell may hold several points).
  Status Validate() const;
};

struct LayerCodecOptions {
  int zstd_level = kTileZstdLevel;
};

// Fails with kInvalidArgument when the tile does not Validate(). Single-byte channels are stored
// raw; single-component integer and float64 channels delta + zigzag + shuffled (neighbouring
// values are close); float32 and multi-component channels byte-shuffled (smooth floating-point
// columns compress better by byte plane).
Result<std::vector<std::uint8_t>> EncodeLayerTile(const LayerTile& tile,
                                                  const LayerCodecOptions& options = {});

// Decodes an untrusted blob: BlobCodec checks (size bound, checksum), then the Cap'n Proto message
// under a traversal limit proportional to its size and a nesting limit of 16 with one totalSize()
// walk, then the header bounds, the channel count, name lengths, types, components and every
// channel's element width and length against count × components, and finally Validate(). Any
// failure is kCorruption naming what is wrong.
Result<LayerTile> DecodeLayerTile(std::span<const std::uint8_t> blob,
                                  std::uint64_t max_raw_bytes = kDefaultMaxRawBytes);

}  // namespace asbuilt
