// Image blobs: the bytes of an image a scan file carries (an E57 images2D JPEG or PNG, kept as
// the file holds it), stored in the `meta` database in chunks.
//
// Owns the key kind "image/" + scan:u32 | image:u16 | chunk:u32 (big-endian, so one scan's images
// are one key prefix and each image's chunks lie in order), each value one blob frame
// (blob_codec.hpp: checksummed; Zstd level 1, which costs little on JPEG/PNG bytes that do not
// compress) of at most kImageChunkBytes raw bytes. `image` is the image's index in
// ScanInfo::images. The chunks of a scan are written before its ScanInfo is published and
// deleted with its other data (engine/ingest/pipeline/ingest_ledger.hpp DeleteScanData), so a
// SourceImage marked `stored` always has its chunks.
// Thread-safety: free functions over a batch, a snapshot or a store.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

inline constexpr std::size_t kImageChunkBytes = 4u << 20;

// The meta key of chunk `chunk` of image `image` of scan `scan`, and the prefix of all a scan's.
std::string ImageChunkKey(std::uint32_t scan, std::uint16_t image, std::uint32_t chunk);
std::string ImageKeyPrefix(std::uint32_t scan);

// Adds the chunk (at most kImageChunkBytes) to `batch`.
void PutImageChunk(WriteBatch& batch, std::uint32_t scan, std::uint16_t image, std::uint32_t chunk,
                   std::span<const std::uint8_t> bytes);

// Calls `each` with the image's bytes chunk by chunk, in order, each decoded and checked.
// kCorruption naming the scan, the image and the chunk when one is missing or does not decode,
// or when they do not add up to `bytes` (the SourceImage's length).
Status ForEachImageChunk(const ReadSnapshot& snapshot, std::uint32_t scan, std::uint16_t image,
                         std::uint64_t bytes,
                         const std::function<Status(std::span<const std::uint8_t>)>& each);

// Deletes every image chunk of `scan`.
Status DeleteImageChunks(TileStore& store, std::uint32_t scan);

}  // namespace asbuilt
