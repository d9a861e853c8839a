// Numbered write batches whose partial application is detectable, for crash and disk-full tests.
//
// Batch b writes the `tiles_per_batch` point tiles of ring row b % ring_rows (columns 0..n-1) of
// one scan, every tile carrying b (all its x quanta equal b, its point count and y values are
// derived from b), plus the ledger entry "batch/" + big-endian b naming b, its row and its tile
// count. Batches are applied in increasing b, so the archive must hold exactly batches 0..n-1 in
// its ledger, and each ring row must hold all tiles of the newest of those batches that wrote it.
// Thread-safety: pure functions over a snapshot or values.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt::testing {

struct BatchLayout {
  std::uint32_t scan = 0;
  std::uint16_t ring_rows = 16;
  std::uint16_t tiles_per_batch = 6;
  std::uint32_t tile_size = 8;  // cells per tile side; up to tile_size² points per tile
};

// The scan record (a grid of ring_rows × tiles_per_batch tiles) the batches' tiles belong to.
ScanInfo BatchScan(const BatchLayout& layout);

// The tile of batch `b` at column `col` of its ring row.
PointTile BatchTile(const BatchLayout& layout, std::uint64_t b, std::uint16_t col);

// Batch `b`: its tiles and its ledger entry.
WriteBatch MakeBatch(const BatchLayout& layout, std::uint64_t b);

struct BatchCheck {
  std::uint64_t committed = 0;  // batches 0..committed-1 are in the ledger
  std::uint64_t tiles = 0;      // tiles of the scan found
  std::vector<std::string> problems;
  bool ok() const { return problems.empty(); }
  std::string Describe() const;  // the problems, one a line
};

// Checks the archive as described above: the ledger is exactly 0..n-1 with consistent entries,
// each ring row holds whole tiles of its newest batch (content compared point by point), and the
// scan holds no other tile.
BatchCheck CheckBatches(const ReadSnapshot& snapshot, const BatchLayout& layout);

}  // namespace asbuilt::testing
