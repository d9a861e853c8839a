#include "storage/layer_tile.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace asbuilt {
namespace {

LayerTile SampleTile(std::uint32_t count) {
  LayerTile tile;
  tile.header = {{7, 16, 3, 5}, 16, 12};
  tile.count = count;
  std::mt19937 rng(3);
  std::vector<float> displacement(3 * count), confidence(count);
  std::vector<double> wide(count);
  std::vector<std::int32_t> signed_values(2 * count);
  std::vector<std::uint32_t> labels(count);
  std::vector<std::uint16_t> small(count);
  std::vector<std::uint8_t> flags(count);
  std::vector<std::int16_t> angles(count);
  std::vector<std::int8_t> ranks(count);
  std::vector<std::int64_t> big(count);
  std::vector<std::uint64_t> offsets(3 * count);
  for (std::uint32_t i = 0; i < count; ++i) {
    angles[i] = static_cast<std::int16_t>(-15000 + 7 * static_cast<int>(i));
    ranks[i] = static_cast<std::int8_t>(static_cast<int>(i % 181) - 90);
    big[i] = -(std::int64_t{1} << 60) + i;
    for (int k = 0; k < 3; ++k)
      offsets[3 * i + k] = (std::uint64_t{1} << 63) + rng();
    for (int k = 0; k < 3; ++k)
      displacement[3 * i + k] = static_cast<float>(static_cast<int>(rng() % 2001) - 1000) * 1e-6f;
    confidence[i] = static_cast<float>(rng() % 1000) / 1000.0f;
    wide[i] = 1e6 + i * 1e-7;
    signed_values[2 * i] = -static_cast<std::int32_t>(i);
    signed_values[2 * i + 1] = static_cast<std::int32_t>(rng());
    labels[i] = rng();
    small[i] = static_cast<std::uint16_t>(rng());
    flags[i] = static_cast<std::uint8_t>(rng() & 3);
  }
  tile.channels.push_back({"displacement", 3, std::move(displacement)});
  tile.channels.push_back({"confidence", 1, std::move(confidence)});
  tile.channels.push_back({"wide", 1, std::move(wide)});
  tile.channels.push_back({"pairs", 2, std::move(signed_values)});
  tile.channels.push_back({"label", 1, std::move(labels)});
  tile.channels.push_back({"small", 1, std::move(small)});
  tile.channels.push_back({"flags", 1, std::move(flags)});
  tile.channels.push_back({"scan_angle", 1, std::move(angles)});
  tile.channels.push_back({"scan_angle_rank", 1, std::move(ranks)});
  tile.channels.push_back({"big", 1, std::move(big)});
  tile.channels.push_back({"wave_offset", 3, std::move(offsets)});
  return tile;
}

void ExpectSameTile(const LayerTile& a, const LayerTile& b) {
  EXPECT_EQ(a.header.key, b.header.key);
  EXPECT_EQ(a.header.width, b.header.width);
  EXPECT_EQ(a.header.height, b.header.height);
  EXPECT_EQ(a.count, b.count);
  ASSERT_EQ(a.channels.size(), b.channels.size());
  for (std::size_t i = 0; i < a.channels.size(); ++i) {
    EXPECT_EQ(a.channels[i].name, b.channels[i].name);
    EXPECT_EQ(a.channels[i].components, b.channels[i].components);
    EXPECT_EQ(a.channels[i].type(), b.channels[i].type());
    EXPECT_TRUE(a.channels[i].values == b.channels[i].values) << a.channels[i].name;
  }
}

TEST(LayerTile, RoundTripsEveryChannelTypeExactly) {
  for (std::uint32_t count : {0u, 1u, 100u, 192u}) {
    const LayerTile tile = SampleTile(count);
    auto blob = EncodeLayerTile(tile);
    ASSERT_TRUE(blob.ok()) << blob.status().ToString();
    auto decoded = DecodeLayerTile(*blob);
    ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
    ExpectSameTile(tile, *decoded);
    ASSERT_NE(decoded->Find("confidence"), nullptr);
    EXPECT_EQ(decoded->Find("confidence")->type(), ChannelType::kFloat32);
    EXPECT_EQ(decoded->Find("missing"), nullptr);
  }
}

TEST(LayerTile, ChannelTypesMatchTheSchemaNumbering) {
  EXPECT_EQ(ChannelTypeBytes(ChannelType::kFloat64), 8u);
  EXPECT_EQ(ChannelTypeBytes(ChannelType::kUint16), 2u);
  EXPECT_EQ(ChannelTypeName(ChannelType::kInt32), "int32");
  LayerChannel channel{"x", 1, std::vector<std::uint16_t>{}};
  EXPECT_EQ(channel.type(), ChannelType::kUint16);
  // The types added for attributes come after the first six, numbered on.
  EXPECT_EQ(static_cast<int>(ChannelType::kInt16), 6);
  EXPECT_EQ(static_cast<int>(ChannelType::kUint64), 9);
  EXPECT_EQ(ChannelTypeName(ChannelType::kInt8), "int8");
  EXPECT_EQ(ChannelTypeBytes(ChannelType::kInt64), 8u);
  EXPECT_EQ((LayerChannel{"y", 1, std::vector<std::int8_t>{}}.type()), ChannelType::kInt8);
  EXPECT_EQ((LayerChannel{"z", 1, std::vector<std::uint64_t>{}}.type()), ChannelType::kUint64);
}

TEST(LayerTile, EncodeRejectsInvalidTiles) {
  auto expect_invalid = [](const LayerTile& tile, const char* why) {
    auto blob = EncodeLayerTile(tile);
    ASSERT_FALSE(blob.ok()) << why;
    EXPECT_EQ(blob.status().code(), StatusCode::kInvalidArgument) << why;
  };
  LayerTile tile = SampleTile(10);
  tile.channels[0].components = 2;  // 30 values no longer match 10 × 2
  expect_invalid(tile, "length against count x components");
  tile = SampleTile(10);
  tile.channels[1].name = "displacement";
  expect_invalid(tile, "duplicate name");
  tile = SampleTile(10);
  tile.channels[1].name.clear();
  expect_invalid(tile, "empty name");
  tile = SampleTile(10);
  tile.channels[1].name.assign(kMaxChannelNameBytes + 1, 'n');
  expect_invalid(tile, "long name");
  tile = SampleTile(10);
  tile.channels[1].components = 0;
  expect_invalid(tile, "zero components");
  tile = SampleTile(10);
  tile.count = 16 * 12 + 1;
  expect_invalid(tile, "more points than cells");
  tile = SampleTile(0);
  tile.channels.clear();
  for (std::size_t i = 0; i <= kMaxLayerChannels; ++i)
    tile.channels.push_back({"c" + std::to_string(i), 1, std::vector<float>{}});
  expect_invalid(tile, "too many channels");
}

TEST(LayerTile, FlippedBytesNeverDecodeToWrongValues) {
  const LayerTile tile = SampleTile(64);
  const auto blob = *EncodeLayerTile(tile);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    auto damaged = blob;
    damaged[rng() % damaged.size()] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    const auto decoded = DecodeLayerTile(damaged);
    if (decoded.ok()) {
      ExpectSameTile(tile, *decoded);  // a flip in bits Zstd ignores
    }
  }
  for (std::size_t size = 0; size < blob.size(); size += 7) {
    const auto decoded = DecodeLayerTile(std::span(blob).first(size));
    ASSERT_FALSE(decoded.ok()) << size;
    EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
  }
}

// A message that passes the checksum but whose count disagrees with its channels: the raw
// Cap'n Proto words are patched and framed again, so only the content is hostile.
TEST(LayerTile, CountThatDisagreesWithChannelLengthsIsCorruption) {
  const LayerTile tile = SampleTile(20);
  std::vector<std::uint8_t> raw;
  ASSERT_TRUE(DecodeBlob(*EncodeLayerTile(tile), raw).ok());
  // Single segment: 8-byte segment table, 8-byte root pointer, then LayerTile's data section,
  // whose first field is `count` (UInt32).
  std::uint32_t count = 0;
  std::memcpy(&count, raw.data() + 16, 4);
  ASSERT_EQ(count, 20u) << "message layout is not the one this test patches";
  for (std::uint32_t patched : {19u, 21u, 16u * 12u + 1u, 0xffffffffu}) {
    auto copy = raw;
    std::memcpy(copy.data() + 16, &patched, 4);
    const auto decoded = DecodeLayerTile(EncodeBlob(copy, 1));
    ASSERT_FALSE(decoded.ok()) << patched;
    EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption) << patched;
  }
}

TEST(LayerTile, GarbageMessagesAreCorruption) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<std::uint8_t> raw(8 * (1 + rng() % 64));
    for (auto& byte : raw)
      byte = static_cast<std::uint8_t>(rng());
    raw[0] = 0;  // one segment, so the reader gets past the table more often
    raw[1] = raw[2] = raw[3] = 0;
    const std::uint32_t words = static_cast<std::uint32_t>(raw.size() / 8 - 1);
    std::memcpy(raw.data() + 4, &words, 4);
    const auto decoded = DecodeLayerTile(EncodeBlob(raw, 1));
    if (!decoded.ok()) {
      EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
    } else {
      EXPECT_TRUE(decoded->Validate().ok());
    }
  }
}

}  // namespace
}  // namespace asbuilt
