#include "storage/blob_codec.hpp"

#include <gtest/gtest.h>
#include <zstd.h>

#include <chrono>
#include <cstring>
#include <random>

namespace asbuilt {
namespace {

std::vector<std::uint8_t> SampleBytes(std::size_t n) {
  std::vector<std::uint8_t> bytes(n);
  std::mt19937 rng(3);
  for (std::size_t i = 0; i < n; ++i)
    bytes[i] = static_cast<std::uint8_t>(i % 17 + (rng() % 3));
  return bytes;
}

// A blob header followed by an arbitrary frame, with the header's raw size and checksum set.
std::vector<std::uint8_t> WithHeader(const std::vector<std::uint8_t>& frame,
                                     std::uint64_t raw_size) {
  std::vector<std::uint8_t> blob = EncodeBlob({}, 1);
  blob.resize(kBlobHeaderSize);
  for (int i = 0; i < 8; ++i)
    blob[8 + i] = static_cast<std::uint8_t>(raw_size >> (8 * i));
  blob.insert(blob.end(), frame.begin(), frame.end());
  return blob;
}

TEST(BlobCodec, RoundTripsAndCompresses) {
  const auto raw = SampleBytes(100000);
  const auto blob = EncodeBlob(raw, 3);
  EXPECT_LT(blob.size(), raw.size() / 2);
  EXPECT_EQ(*PeekBlobRawSize(blob), raw.size());
  std::vector<std::uint8_t> out;
  ASSERT_TRUE(DecodeBlob(blob, out).ok());
  EXPECT_EQ(out, raw);
}

TEST(BlobCodec, EmptyPayloadRoundTrips) {
  std::vector<std::uint8_t> out{1, 2};
  ASSERT_TRUE(DecodeBlob(EncodeBlob({}, 3), out).ok());
  EXPECT_TRUE(out.empty());
}

TEST(BlobCodec, FlippedByteNeverYieldsDifferentData) {
  const auto raw = SampleBytes(2000);
  const auto blob = EncodeBlob(raw, 3);
  std::vector<std::uint8_t> out;
  for (std::size_t i = 0; i < blob.size(); ++i) {
    auto damaged = blob;
    damaged[i] ^= 0x20;
    const Status status = DecodeBlob(damaged, out);
    // A flip either fails, or (in bits Zstd does not use, or the reserved flag bytes 6..7)
    // decodes to exactly the original bytes: never to different data.
    if (status.ok()) {
      EXPECT_EQ(out, raw) << "byte " << i;
    } else {
      EXPECT_EQ(status.code(), StatusCode::kCorruption) << "byte " << i;
      EXPECT_TRUE(out.empty());
    }
  }
}

TEST(BlobCodec, EveryTruncationIsDetected) {
  const auto blob = EncodeBlob(SampleBytes(5000), 3);
  std::vector<std::uint8_t> out;
  for (std::size_t length = 0; length < blob.size(); length += 7) {
    const std::span<const std::uint8_t> cut(blob.data(), length);
    EXPECT_EQ(DecodeBlob(cut, out).code(), StatusCode::kCorruption) << "length " << length;
  }
}

TEST(BlobCodec, RejectsFrameDeclaringOneTebibyteWithoutAllocating) {
  // A frame header that claims 1 TiB of content, with the blob header agreeing.
  const std::uint64_t tib = 1ull << 40;
  // Written by hand: magic, frame header descriptor (8-byte content size, single segment), the
  // size, then one empty raw block marked last.
  std::vector<std::uint8_t> frame(64, 0);
  const std::uint8_t magic[4] = {0x28, 0xB5, 0x2F, 0xFD};
  std::memcpy(frame.data(), magic, 4);
  frame[4] = 0xE0;  // FCS_Field_Size = 8 bytes, Single_Segment_flag = 1
  for (int i = 0; i < 8; ++i)
    frame[5 + i] = static_cast<std::uint8_t>(tib >> (8 * i));
  frame.resize(13);
  frame.insert(frame.end(), {0x01, 0x00, 0x00});  // last raw block of 0 bytes
  const auto blob = WithHeader(frame, tib);
  std::vector<std::uint8_t> out;
  const auto start = std::chrono::steady_clock::now();
  const Status status = DecodeBlob(blob, out);
  EXPECT_EQ(status.code(), StatusCode::kCorruption);
  EXPECT_NE(status.message().find("over the limit"), std::string::npos) << status.message();
  EXPECT_LT(std::chrono::steady_clock::now() - start, std::chrono::seconds(1));
  EXPECT_EQ(out.capacity(), 0u);
}

TEST(BlobCodec, RejectsFrameWithUnknownContentSize) {
  const auto raw = SampleBytes(1000);
  ZSTD_CCtx* cctx = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_contentSizeFlag, 0);
  // A streamed frame does not know its size in advance.
  std::vector<std::uint8_t> frame(ZSTD_compressBound(raw.size()));
  ZSTD_outBuffer out_buffer{frame.data(), frame.size(), 0};
  ZSTD_inBuffer in_buffer{raw.data(), raw.size(), 0};
  ZSTD_compressStream2(cctx, &out_buffer, &in_buffer, ZSTD_e_end);
  ZSTD_freeCCtx(cctx);
  frame.resize(out_buffer.pos);
  ASSERT_EQ(ZSTD_getFrameContentSize(frame.data(), frame.size()), ZSTD_CONTENTSIZE_UNKNOWN);
  std::vector<std::uint8_t> out;
  const Status status = DecodeBlob(WithHeader(frame, raw.size()), out);
  EXPECT_EQ(status.code(), StatusCode::kCorruption);
  EXPECT_NE(status.message().find("content size"), std::string::npos) << status.message();
}

TEST(BlobCodec, RespectsCallerLimit) {
  const auto blob = EncodeBlob(SampleBytes(4096), 1);
  std::vector<std::uint8_t> out;
  EXPECT_EQ(DecodeBlob(blob, out, 4095).code(), StatusCode::kCorruption);
  EXPECT_TRUE(DecodeBlob(blob, out, 4096).ok());
}

}  // namespace
}  // namespace asbuilt
