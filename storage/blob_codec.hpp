// BlobCodec: the frame every stored value travels in.
//
// Layout (little-endian): magic "ASBT" (4) | codec version u16 | flags u16 | raw size u64 |
// XXH3-64 of the raw bytes u64 | one Zstd frame whose declared content size equals raw size.
// Decoding treats the blob as untrusted: the raw size is bounded by the caller's limit before any
// allocation, the Zstd frame must declare exactly that size, decompression never writes past it,
// and the checksum must match. A failed decode returns kCorruption and never a partial result.
// Thread-safety: free functions; each call uses thread-local Zstd contexts.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

inline constexpr std::size_t kBlobHeaderSize = 24;
inline constexpr std::uint16_t kBlobCodecVersion = 1;
// Default ceiling for one decoded value (a 4096² tile of points is ~200 MiB raw; LMDB values
// are far smaller in practice). Callers may pass a tighter limit.
inline constexpr std::uint64_t kDefaultMaxRawBytes = 256ull << 20;
// Zstd level of stored tiles: level 1 stores point tiles within 0.5 % of level 3's size and
// encodes ~20 % faster; decode speed is the same (bench/storage_bench.cpp, storage/README.md).
inline constexpr int kTileZstdLevel = 1;

// Compresses `raw` at Zstd `level` (1..19). REQUIRES: raw.size() <= kDefaultMaxRawBytes.
std::vector<std::uint8_t> EncodeBlob(std::span<const std::uint8_t> raw, int level);

// The raw size a blob declares, after checking magic and version (no decompression).
Result<std::uint64_t> PeekBlobRawSize(std::span<const std::uint8_t> blob);

// Decompresses and verifies `blob` into `out` (resized to the raw size).
// Errors (kCorruption): short header, bad magic, unknown version, raw size over `max_raw_bytes`,
// a Zstd frame with an unknown or different content size, trailing bytes, checksum mismatch.
Status DecodeBlob(std::span<const std::uint8_t> blob, std::vector<std::uint8_t>& out,
                  std::uint64_t max_raw_bytes = kDefaultMaxRawBytes);

// As DecodeBlob, into the first `raw_size` bytes of `buffer`, which grows when too small and is
// never shrunk (so a buffer reused across calls allocates once). On failure raw_size is 0 and the
// buffer's contents are unspecified.
Status DecodeBlobInto(std::span<const std::uint8_t> blob, std::vector<std::uint8_t>& buffer,
                      std::size_t& raw_size, std::uint64_t max_raw_bytes = kDefaultMaxRawBytes);

}  // namespace asbuilt
