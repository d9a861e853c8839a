#include "storage/point_tile.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <random>

namespace asbuilt {
namespace {

PointTile SampleTile(std::size_t side = 32, bool colour = true) {
  PointTile tile;
  tile.header = {{2, 0, 5, 9}, static_cast<std::uint16_t>(side), static_cast<std::uint16_t>(side)};
  tile.quantum = 1e-4;
  tile.origin = {12345, -6789, 1000};
  std::mt19937 rng(11);
  for (std::uint32_t cell = 0; cell < side * side; ++cell) {
    if (rng() % 10 == 0) continue;  // a no-return cell
    tile.cells.push_back(cell);
    tile.x.push_back(static_cast<std::int32_t>(cell * 70 + rng() % 9));
    tile.y.push_back(-static_cast<std::int32_t>(cell * 3) + static_cast<std::int32_t>(rng() % 9));
    tile.z.push_back(static_cast<std::int32_t>(40000 - cell));
    tile.intensity.push_back(static_cast<std::uint16_t>(rng()));
    tile.flags.push_back(rng() % 50 == 0 ? kFlagOutlier : 0);
    if (colour) tile.rgb.insert(tile.rgb.end(), {static_cast<std::uint8_t>(cell), 20, 30});
  }
  return tile;
}

void ExpectSameTile(const PointTile& a, const PointTile& b) {
  EXPECT_EQ(a.header.key, b.header.key);
  EXPECT_EQ(a.header.width, b.header.width);
  EXPECT_EQ(a.header.height, b.header.height);
  EXPECT_EQ(a.quantum, b.quantum);
  EXPECT_EQ(a.origin, b.origin);
  EXPECT_EQ(a.cells, b.cells);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.intensity, b.intensity);
  EXPECT_EQ(a.flags, b.flags);
  EXPECT_EQ(a.rgb, b.rgb);
  EXPECT_EQ(a.range, b.range);
}

TEST(PointTile, RoundTripsEveryColumnUnderEveryCoding) {
  const PointTile tile = SampleTile();
  for (ColumnCoding coding :
       {ColumnCoding::kRaw, ColumnCoding::kShuffle, ColumnCoding::kDeltaZigzagShuffle}) {
    PointCodecOptions options;
    options.xyz_coding = options.cell_coding = options.intensity_coding = coding;
    const auto blob = EncodePointTile(tile, options);
    ASSERT_TRUE(blob.ok()) << blob.status().ToString();
    const auto decoded = DecodePointTile(*blob);
    ASSERT_TRUE(decoded.ok()) << decoded.status().ToString();
    ExpectSameTile(tile, *decoded);
  }
}

TEST(PointTile, PositionAppliesOriginAndQuantum) {
  const PointTile tile = SampleTile();
  const auto p = tile.Position(0);
  EXPECT_DOUBLE_EQ(p[0], (12345 + tile.x[0]) * 1e-4);
  EXPECT_DOUBLE_EQ(p[2], (1000 + tile.z[0]) * 1e-4);
}

TEST(PointTile, EncodeRejectsInvalidTiles) {
  PointTile unordered = SampleTile(8, false);
  std::swap(unordered.cells[0], unordered.cells[1]);
  EXPECT_EQ(EncodePointTile(unordered).status().code(), StatusCode::kInvalidArgument);
  PointTile outside = SampleTile(8, false);
  outside.cells.back() = 64;
  EXPECT_EQ(EncodePointTile(outside).status().code(), StatusCode::kInvalidArgument);
  PointTile ragged = SampleTile(8, false);
  ragged.z.pop_back();
  EXPECT_EQ(EncodePointTile(ragged).status().code(), StatusCode::kInvalidArgument);
}

TEST(PointTile, ACellMayHoldSeveralPointsInARow) {
  // Points stacked behind a cell's nearest: repeated cells, consecutive, round-trip exactly.
  PointTile tile = SampleTile(8, true);
  PointTile stacked;
  stacked.header = tile.header;
  stacked.quantum = tile.quantum;
  stacked.origin = tile.origin;
  for (std::size_t i = 0; i < tile.size(); ++i) {
    const int copies = 1 + static_cast<int>(i % 3);  // 1, 2 or 3 points in the cell
    for (int k = 0; k < copies; ++k) {
      stacked.cells.push_back(tile.cells[i]);
      stacked.x.push_back(tile.x[i] * (k + 1));
      stacked.y.push_back(tile.y[i] * (k + 1));
      stacked.z.push_back(tile.z[i] * (k + 1));
      stacked.intensity.push_back(static_cast<std::uint16_t>(tile.intensity[i] + k));
      stacked.flags.push_back(0);
      stacked.rgb.insert(stacked.rgb.end(), {1, 2, static_cast<std::uint8_t>(k)});
    }
  }
  ASSERT_TRUE(stacked.Validate().ok());
  auto blob = EncodePointTile(stacked);
  ASSERT_TRUE(blob.ok()) << blob.status().ToString();
  auto back = DecodePointTile(*blob);
  ASSERT_TRUE(back.ok()) << back.status().ToString();
  ExpectSameTile(*back, stacked);
  EXPECT_GT(back->size(), tile.size() * 3 / 2);
  // Descending cells stay an error: a cell's points must be consecutive.
  std::swap(stacked.cells[0], stacked.cells.back());
  EXPECT_EQ(EncodePointTile(stacked).status().code(), StatusCode::kInvalidArgument);
}

TEST(PointTile, FlippedBytesNeverDecodeToWrongPoints) {
  const PointTile tile = SampleTile(16);
  const auto blob = *EncodePointTile(tile);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    auto damaged = blob;
    const std::size_t at = rng() % damaged.size();
    damaged[at] ^= static_cast<std::uint8_t>(1 + rng() % 255);
    const auto decoded = DecodePointTile(damaged);
    if (decoded.ok()) ExpectSameTile(tile, *decoded);  // a flip in bits Zstd ignores
  }
}

// Frames hand-made Cap'n Proto words (segment table included) as a valid blob, so only the
// message itself is hostile.
std::vector<std::uint8_t> BlobOfWords(const std::vector<std::uint64_t>& words) {
  std::vector<std::uint8_t> raw(words.size() * 8);
  std::memcpy(raw.data(), words.data(), raw.size());
  return EncodeBlob(raw, 1);
}

std::uint64_t StructPointer(std::int32_t offset_words, std::uint16_t data_words,
                            std::uint16_t pointers) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(offset_words) << 2)) |
         (static_cast<std::uint64_t>(data_words) << 32) |
         (static_cast<std::uint64_t>(pointers) << 48);
}

TEST(PointTile, DeeplyNestedMessageFailsInBoundedTime) {
  constexpr int kDepth = 10000;
  std::vector<std::uint64_t> words;
  words.push_back(static_cast<std::uint64_t>(kDepth + 1) << 32);  // 1 segment of kDepth+1 words
  // Root: a struct with no data and one pointer, whose pointer is the next word, and so on.
  for (int i = 0; i <= kDepth; ++i)
    words.push_back(StructPointer(0, 0, 1));
  const auto start = std::chrono::steady_clock::now();
  const auto decoded = DecodePointTile(BlobOfWords(words));
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(2));
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
}

TEST(PointTile, OutOfRangePointerIsAnError) {
  std::vector<std::uint64_t> words;
  words.push_back(static_cast<std::uint64_t>(2) << 32);  // 1 segment of 2 words
  words.push_back(StructPointer(1000000, 4, 14));        // root points far past the segment
  words.push_back(0);
  const auto decoded = DecodePointTile(BlobOfWords(words));
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
}

TEST(PointTile, SegmentTableLargerThanMessageIsAnError) {
  std::vector<std::uint64_t> words;
  words.push_back(static_cast<std::uint64_t>(1u << 30) << 32);  // claims 2^30 words
  words.push_back(StructPointer(0, 0, 0));
  const auto decoded = DecodePointTile(BlobOfWords(words));
  ASSERT_FALSE(decoded.ok());
  EXPECT_EQ(decoded.status().code(), StatusCode::kCorruption);
}

}  // namespace
}  // namespace asbuilt
