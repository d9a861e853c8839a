#include "storage/tile_key.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <vector>

namespace asbuilt {
namespace {

TEST(TileKey, EncodesBigEndianFields) {
  const auto bytes = EncodeTileKey({0x01020304, 0x0506, 0x0708, 0x090a});
  const std::array<std::uint8_t, 10> expected = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  EXPECT_EQ(bytes, expected);
  EXPECT_EQ(*DecodeTileKey(bytes), (TileKey{0x01020304, 0x0506, 0x0708, 0x090a}));
}

TEST(TileKey, ByteOrderIsScanLayerRowColumnOrder) {
  std::mt19937 rng(7);
  std::vector<TileKey> keys;
  for (int i = 0; i < 500; ++i)
    keys.push_back({static_cast<std::uint32_t>(rng() % 3 * 70000),
                    static_cast<std::uint16_t>(rng() % 3), static_cast<std::uint16_t>(rng() % 300),
                    static_cast<std::uint16_t>(rng() % 300)});
  auto by_bytes = keys;
  std::sort(keys.begin(), keys.end());
  std::sort(by_bytes.begin(), by_bytes.end(),
            [](const TileKey& a, const TileKey& b) { return EncodeTileKey(a) < EncodeTileKey(b); });
  EXPECT_EQ(keys, by_bytes);
}

TEST(TileKey, RejectsWrongLength) {
  const std::uint8_t short_key[9] = {};
  const auto decoded = DecodeTileKey(short_key);
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
}

}  // namespace
}  // namespace asbuilt
