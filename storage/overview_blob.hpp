// Overview blobs: a scan's stored overview — the coarse zooms of its web-map pyramid, one set per
// image kind (engine/imaging/stored_overview.hpp renders, writes and checks them) — in the `meta`
// database.
//
// Owns the key kind "overview/" + scan:u32 | kind:u8 (the overview's head: what it was rendered
// with and from, written last) and "overview/" + scan:u32 | kind:u8 | zoom:u8 | x:u32 | y:u32
// (one tile's PNG), big-endian, so a scan's overviews are one prefix and a kind's head sorts
// before its tiles; each value one blob frame (blob_codec.hpp: checksummed). `kind` is the
// caller's code (ImageKind); storage gives it no meaning. In `meta` rather than `tiles` as the
// image blobs (image_blob.hpp): they are no tiles of the grid. Deleted with the scan's data.
// Thread-safety: free functions over a batch, a snapshot or a store.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// The most a head or a tile may decode to (a 256 × 256 RGBA PNG is at most ~260 KB).
inline constexpr std::uint64_t kOverviewMaxRawBytes = 4u << 20;

std::string OverviewScanPrefix(std::uint32_t scan);
std::string OverviewKindPrefix(std::uint32_t scan, std::uint8_t kind);  // also the head's key
std::string OverviewTileKey(std::uint32_t scan, std::uint8_t kind, std::uint8_t zoom,
                            std::uint32_t x, std::uint32_t y);

void PutOverviewHead(WriteBatch& batch, std::uint32_t scan, std::uint8_t kind,
                     std::span<const std::uint8_t> head);
void PutOverviewTile(WriteBatch& batch, std::uint32_t scan, std::uint8_t kind, std::uint8_t zoom,
                     std::uint32_t x, std::uint32_t y, std::span<const std::uint8_t> png);

// The head's or the tile's bytes, or nullopt when none is stored. kCorruption naming the scan,
// the kind (and the tile) when the value does not decode.
Result<std::optional<std::vector<std::uint8_t>>> ReadOverviewHead(const ReadSnapshot& snapshot,
                                                                  std::uint32_t scan,
                                                                  std::uint8_t kind);
Result<std::optional<std::vector<std::uint8_t>>> ReadOverviewTile(const ReadSnapshot& snapshot,
                                                                  std::uint32_t scan,
                                                                  std::uint8_t kind,
                                                                  std::uint8_t zoom,
                                                                  std::uint32_t x, std::uint32_t y);

// Every stored overview value decoded (magic, version, size, checksum): one line per value that
// does not, naming the scan, the kind and the tile (what `verify` runs over them).
Result<std::vector<std::string>> CheckOverviewRecords(const ReadSnapshot& snapshot);

// Deletes the overview of one kind (head first: it sorts first), or every overview of `scan`.
// REQUIRES: no snapshot of this thread is open.
Status DeleteOverview(TileStore& store, std::uint32_t scan, std::uint8_t kind);
Status DeleteOverviews(TileStore& store, std::uint32_t scan);

}  // namespace asbuilt
