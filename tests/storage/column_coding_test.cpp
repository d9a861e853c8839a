#include "storage/column_coding.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

namespace asbuilt {
namespace {

template <typename T>
std::vector<std::uint8_t> AsBytes(const std::vector<T>& values) {
  std::vector<std::uint8_t> bytes(values.size() * sizeof(T));
  if (!values.empty()) std::memcpy(bytes.data(), values.data(), bytes.size());
  return bytes;
}

TEST(ColumnCoding, EveryCodingRoundTripsEveryWidth) {
  std::mt19937_64 rng(1);
  for (std::size_t width : {1u, 2u, 4u, 8u}) {
    for (ColumnCoding coding :
         {ColumnCoding::kRaw, ColumnCoding::kShuffle, ColumnCoding::kDeltaZigzagShuffle}) {
      std::vector<std::uint8_t> bytes(width * 1001);
      for (auto& b : bytes)
        b = static_cast<std::uint8_t>(rng());
      const auto coded = EncodeColumn(bytes, width, coding);
      std::vector<std::uint8_t> decoded;
      ASSERT_TRUE(DecodeColumn(coded, width, 1001, coding, decoded).ok());
      EXPECT_EQ(decoded, bytes) << "width " << width << " coding " << static_cast<int>(coding);
    }
  }
}

TEST(ColumnCoding, DeltaOfSmoothSignedValuesLeavesHighPlanesZero) {
  std::vector<std::int32_t> values;
  for (int i = 0; i < 1000; ++i)
    values.push_back(-50000 + 3 * i + (i % 5) - 2);
  const auto coded = EncodeColumn(AsBytes(values), 4, ColumnCoding::kDeltaZigzagShuffle);
  // Planes 2 and 3 (bytes 2000..3999) are zero except for the first delta.
  std::size_t nonzero_high = 0;
  for (std::size_t i = 2001; i < 4000; ++i)
    nonzero_high += coded[i] != 0;
  EXPECT_LE(nonzero_high, 2u);
}

TEST(ColumnCoding, RejectsLengthMismatchAndBadWidth) {
  std::vector<std::uint8_t> out;
  const std::vector<std::uint8_t> coded(10);
  EXPECT_EQ(DecodeColumn(coded, 4, 3, ColumnCoding::kRaw, out).code(), StatusCode::kCorruption);
  EXPECT_EQ(DecodeColumn(coded, 3, 3, ColumnCoding::kRaw, out).code(), StatusCode::kCorruption);
  EXPECT_EQ(DecodeColumn(coded, 2, 5, static_cast<ColumnCoding>(9), out).code(),
            StatusCode::kCorruption);
}

}  // namespace
}  // namespace asbuilt
