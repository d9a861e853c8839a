#include "storage/blob_codec.hpp"

#include <xxhash.h>
#include <zstd.h>

#include <cassert>
#include <cstring>
#include <memory>
#include <string>

namespace asbuilt {
namespace {

constexpr std::uint8_t kMagic[4] = {'A', 'S', 'B', 'T'};

struct ZstdContexts {
  std::unique_ptr<ZSTD_CCtx, decltype(&ZSTD_freeCCtx)> compress{ZSTD_createCCtx(), ZSTD_freeCCtx};
  std::unique_ptr<ZSTD_DCtx, decltype(&ZSTD_freeDCtx)> decompress{ZSTD_createDCtx(), ZSTD_freeDCtx};
};

ZstdContexts& Contexts() {
  thread_local ZstdContexts contexts;
  return contexts;
}

void PutLe(std::uint8_t* at, std::uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i)
    at[i] = static_cast<std::uint8_t>(value >> (8 * i));
}

std::uint64_t GetLe(const std::uint8_t* at, int bytes) {
  std::uint64_t value = 0;
  for (int i = bytes - 1; i >= 0; --i)
    value = (value << 8) | at[i];
  return value;
}

}  // namespace

std::vector<std::uint8_t> EncodeBlob(std::span<const std::uint8_t> raw, int level) {
  assert(raw.size() <= kDefaultMaxRawBytes);
  std::vector<std::uint8_t> blob(kBlobHeaderSize + ZSTD_compressBound(raw.size()));
  std::memcpy(blob.data(), kMagic, 4);
  PutLe(blob.data() + 4, kBlobCodecVersion, 2);
  PutLe(blob.data() + 6, 0, 2);
  PutLe(blob.data() + 8, raw.size(), 8);
  PutLe(blob.data() + 16, XXH3_64bits(raw.data(), raw.size()), 8);
  ZSTD_CCtx* cctx = Contexts().compress.get();
  ZSTD_CCtx_reset(cctx, ZSTD_reset_session_only);
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_compressionLevel, level);
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_contentSizeFlag, 1);
  ZSTD_CCtx_setParameter(cctx, ZSTD_c_checksumFlag, 0);  // XXH3 of the raw bytes covers it
  const std::size_t written = ZSTD_compress2(cctx, blob.data() + kBlobHeaderSize,
                                             blob.size() - kBlobHeaderSize, raw.data(), raw.size());
  assert(!ZSTD_isError(written));  // the buffer is compressBound-sized
  blob.resize(kBlobHeaderSize + written);
  return blob;
}

Result<std::uint64_t> PeekBlobRawSize(std::span<const std::uint8_t> blob) {
  if (blob.size() < kBlobHeaderSize)
    return Status::Corruption("blob of " + std::to_string(blob.size()) +
                              " bytes is shorter than its header");
  if (std::memcmp(blob.data(), kMagic, 4) != 0) return Status::Corruption("blob has a bad magic");
  const auto version = GetLe(blob.data() + 4, 2);
  if (version != kBlobCodecVersion)
    return Status::Corruption("blob codec version " + std::to_string(version) + " is unknown");
  return GetLe(blob.data() + 8, 8);
}

Status DecodeBlob(std::span<const std::uint8_t> blob, std::vector<std::uint8_t>& out,
                  std::uint64_t max_raw_bytes) {
  std::size_t raw_size = 0;
  const Status status = DecodeBlobInto(blob, out, raw_size, max_raw_bytes);
  out.resize(raw_size);
  return status;
}

Status DecodeBlobInto(std::span<const std::uint8_t> blob, std::vector<std::uint8_t>& buffer,
                      std::size_t& raw_size_out, std::uint64_t max_raw_bytes) {
  raw_size_out = 0;
  ASBUILT_ASSIGN_OR_RETURN(const std::uint64_t raw_size, PeekBlobRawSize(blob));
  if (raw_size > max_raw_bytes)
    return Status::Corruption("blob declares " + std::to_string(raw_size) +
                              " raw bytes, over the limit of " + std::to_string(max_raw_bytes));
  const std::uint64_t checksum = GetLe(blob.data() + 16, 8);
  const std::uint8_t* frame = blob.data() + kBlobHeaderSize;
  const std::size_t frame_size = blob.size() - kBlobHeaderSize;

  // The frame must declare its size, agree with the header, and span the rest of the blob.
  const unsigned long long declared = ZSTD_getFrameContentSize(frame, frame_size);
  if (declared == ZSTD_CONTENTSIZE_UNKNOWN)
    return Status::Corruption("blob's Zstd frame does not declare its content size");
  if (declared == ZSTD_CONTENTSIZE_ERROR)
    return Status::Corruption("blob's Zstd frame header is invalid");
  if (declared != raw_size)
    return Status::Corruption("blob's Zstd frame declares " + std::to_string(declared) +
                              " bytes but its header " + std::to_string(raw_size));
  const std::size_t compressed = ZSTD_findFrameCompressedSize(frame, frame_size);
  if (ZSTD_isError(compressed)) return Status::Corruption("blob's Zstd frame is truncated");
  if (compressed != frame_size) return Status::Corruption("blob has bytes after its Zstd frame");

  // Grow only: a reused buffer then costs neither an allocation nor a zero fill per blob.
  if (buffer.size() < raw_size) buffer.resize(raw_size);
  ZSTD_DCtx* dctx = Contexts().decompress.get();
  ZSTD_DCtx_reset(dctx, ZSTD_reset_session_only);
  // Bound the window so a crafted frame cannot make Zstd allocate more than the output needs.
  ZSTD_DCtx_setParameter(dctx, ZSTD_d_windowLogMax, 27);
  const std::size_t produced =
      ZSTD_decompressDCtx(dctx, buffer.data(), raw_size, frame, frame_size);
  if (ZSTD_isError(produced) || produced != raw_size) {
    return Status::Corruption(
        std::string("blob's Zstd frame does not decode: ") +
        (ZSTD_isError(produced) ? ZSTD_getErrorName(produced) : "short output"));
  }
  if (XXH3_64bits(buffer.data(), raw_size) != checksum)
    return Status::Corruption("blob checksum mismatch");
  raw_size_out = raw_size;
  return Status::Ok();
}

}  // namespace asbuilt
