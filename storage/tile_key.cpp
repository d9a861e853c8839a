#include "storage/tile_key.hpp"

#include <algorithm>

namespace asbuilt {

std::array<std::uint8_t, kTileKeySize> EncodeTileKey(const TileKey& key) {
  std::array<std::uint8_t, kTileKeySize> out{};
  auto put = [&out](std::size_t at, std::uint64_t value, int bytes) {
    for (int i = 0; i < bytes; ++i)
      out[at + i] = static_cast<std::uint8_t>(value >> (8 * (bytes - 1 - i)));
  };
  put(0, key.scan, 4);
  put(4, key.layer, 2);
  put(6, key.tile_row, 2);
  put(8, key.tile_col, 2);
  return out;
}

Result<TileKey> DecodeTileKey(std::span<const std::uint8_t> bytes) {
  if (bytes.size() != kTileKeySize)
    return Status::Corruption("tile key of " + std::to_string(bytes.size()) + " bytes, expected " +
                              std::to_string(kTileKeySize));
  auto get = [&bytes](std::size_t at, int count) {
    std::uint32_t value = 0;
    for (int i = 0; i < count; ++i)
      value = (value << 8) | bytes[at + i];
    return value;
  };
  TileKey key;
  key.scan = get(0, 4);
  key.layer = static_cast<std::uint16_t>(get(4, 2));
  key.tile_row = static_cast<std::uint16_t>(get(6, 2));
  key.tile_col = static_cast<std::uint16_t>(get(8, 2));
  return key;
}

std::array<std::uint8_t, kScanKeyPrefixSize> ScanKeyPrefix(std::uint32_t scan) {
  const auto key = EncodeTileKey({scan, 0, 0, 0});
  std::array<std::uint8_t, kScanKeyPrefixSize> prefix{};
  std::copy(key.begin(), key.begin() + kScanKeyPrefixSize, prefix.begin());
  return prefix;
}

std::array<std::uint8_t, kLayerKeyPrefixSize> LayerKeyPrefix(std::uint32_t scan,
                                                             std::uint16_t layer) {
  const auto key = EncodeTileKey({scan, layer, 0, 0});
  std::array<std::uint8_t, kLayerKeyPrefixSize> prefix{};
  std::copy(key.begin(), key.begin() + kLayerKeyPrefixSize, prefix.begin());
  return prefix;
}

std::string DescribeTileKey(const TileKey& key) {
  return "scan " + std::to_string(key.scan) + " layer " + std::to_string(key.layer) + " tile (" +
         std::to_string(key.tile_row) + ", " + std::to_string(key.tile_col) + ")";
}

std::size_t TileKeyHash::operator()(const TileKey& key) const noexcept {
  const std::uint64_t packed = (std::uint64_t{key.scan} << 32) ^ (std::uint64_t{key.layer} << 48) ^
                               (std::uint64_t{key.tile_row} << 16) ^ key.tile_col;
  return std::hash<std::uint64_t>{}(packed * 0x9E3779B97F4A7C15ull);
}

}  // namespace asbuilt
