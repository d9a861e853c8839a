// The 10-byte key of a tile in the `tiles` database: scan:u32 | layer:u16 | tile_row:u16 |
// tile_col:u16, big-endian, so LMDB's byte order is scan-major, then layer, then row-major.
//
// Owns: the on-disk key encoding (it is part of the archive format, hence in storage/; the
// geometric meaning of rows and columns — neighbours, azimuth wrap — is index/'s TileGrid).
// Thread-safety: pure functions and value types.
#pragma once

#include <array>
#include <compare>
#include <cstdint>
#include <span>
#include <string>

#include "storage/status.hpp"

namespace asbuilt {

inline constexpr std::size_t kTileKeySize = 10;

struct TileKey {
  std::uint32_t scan = 0;
  std::uint16_t layer = 0;
  std::uint16_t tile_row = 0;
  std::uint16_t tile_col = 0;

  friend auto operator<=>(const TileKey&, const TileKey&) = default;
};

std::array<std::uint8_t, kTileKeySize> EncodeTileKey(const TileKey& key);

// Fails with kCorruption when `bytes` is not exactly kTileKeySize long.
Result<TileKey> DecodeTileKey(std::span<const std::uint8_t> bytes);

// Keys of one scan share its 4-byte prefix (scan:u32), keys of one layer of a scan the 6-byte
// prefix (scan:u32 | layer:u16): what to iterate or delete to reach all of them.
inline constexpr std::size_t kScanKeyPrefixSize = 4;
inline constexpr std::size_t kLayerKeyPrefixSize = 6;
std::array<std::uint8_t, kScanKeyPrefixSize> ScanKeyPrefix(std::uint32_t scan);
std::array<std::uint8_t, kLayerKeyPrefixSize> LayerKeyPrefix(std::uint32_t scan,
                                                             std::uint16_t layer);

// "scan 3 layer 1 tile (7, 12)": how errors name a tile.
std::string DescribeTileKey(const TileKey& key);

struct TileKeyHash {
  std::size_t operator()(const TileKey& key) const noexcept;
};

}  // namespace asbuilt
