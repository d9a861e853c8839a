#include "tests/support/numbered_batches.hpp"

#include <algorithm>
#include <array>
#include <optional>

namespace asbuilt::testing {
namespace {

constexpr std::string_view kLedgerPrefix = "batch/";

std::uint64_t Mix(std::uint64_t x) {  // splitmix64: content that does not compress away
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

std::string LedgerKey(std::uint64_t b) {
  std::string key(kLedgerPrefix);
  for (int shift = 56; shift >= 0; shift -= 8)
    key.push_back(static_cast<char>((b >> shift) & 0xff));
  return key;
}

std::string LedgerValue(const BatchLayout& layout, std::uint64_t b) {
  return "batch " + std::to_string(b) + " row " + std::to_string(b % layout.ring_rows) + " tiles " +
         std::to_string(layout.tiles_per_batch);
}

std::vector<std::uint8_t> Bytes(const std::string& text) {
  return {text.begin(), text.end()};
}

std::string Text(std::span<const std::uint8_t> bytes) {
  return {bytes.begin(), bytes.end()};
}

bool SamePoints(const PointTile& a, const PointTile& b) {
  return a.header.key == b.header.key && a.header.width == b.header.width &&
         a.header.height == b.header.height && a.quantum == b.quantum && a.origin == b.origin &&
         a.cells == b.cells && a.x == b.x && a.y == b.y && a.z == b.z &&
         a.intensity == b.intensity && a.flags == b.flags && a.rgb == b.rgb && a.range == b.range;
}

}  // namespace

ScanInfo BatchScan(const BatchLayout& layout) {
  ScanInfo scan;
  scan.id = layout.scan;
  scan.name = "batches-" + std::to_string(layout.scan);
  scan.columns = layout.tile_size * layout.tiles_per_batch;
  scan.rows = layout.tile_size * layout.ring_rows;
  scan.tile_size = layout.tile_size;
  return scan;
}

PointTile BatchTile(const BatchLayout& layout, std::uint64_t b, std::uint16_t col) {
  PointTile tile;
  const auto row = static_cast<std::uint16_t>(b % layout.ring_rows);
  const auto side = static_cast<std::uint16_t>(layout.tile_size);
  tile.header = {{layout.scan, kPointsLayer, row, col}, side, side};
  tile.origin = {static_cast<std::int64_t>(col) * 1000, static_cast<std::int64_t>(row) * 1000, 0};
  const std::uint32_t cells = layout.tile_size * layout.tile_size;
  const std::uint32_t points = 1 + static_cast<std::uint32_t>(Mix(b) % cells);
  for (std::uint32_t i = 0; i < points; ++i) {
    const std::uint64_t noise = Mix((b << 20) ^ (std::uint64_t{col} << 12) ^ i);
    tile.cells.push_back(i);
    tile.x.push_back(static_cast<std::int32_t>(b));
    tile.y.push_back(static_cast<std::int32_t>(noise & 0xfffff));
    tile.z.push_back(static_cast<std::int32_t>(col));
    tile.intensity.push_back(static_cast<std::uint16_t>(noise >> 48));
    tile.flags.push_back(0);
  }
  return tile;
}

WriteBatch MakeBatch(const BatchLayout& layout, std::uint64_t b) {
  WriteBatch batch;
  for (std::uint16_t col = 0; col < layout.tiles_per_batch; ++col) {
    const PointTile tile = BatchTile(layout, b, col);
    batch.Put(Db::kTiles, EncodeTileKey(tile.header.key),
              EncodePointTile(tile, {.zstd_level = 1}).value());
  }
  batch.Put(Db::kLedger, LedgerKey(b), Bytes(LedgerValue(layout, b)));
  return batch;
}

std::string BatchCheck::Describe() const {
  std::string text;
  for (const std::string& problem : problems)
    text += problem + "\n";
  return text;
}

BatchCheck CheckBatches(const ReadSnapshot& snapshot, const BatchLayout& layout) {
  BatchCheck check;
  auto problem = [&](std::string text) {
    if (check.problems.size() < 20) check.problems.push_back(std::move(text));
  };
  const std::string prefix(kLedgerPrefix);
  const std::span<const std::uint8_t> prefix_bytes(
      reinterpret_cast<const std::uint8_t*>(prefix.data()), prefix.size());
  Status status = snapshot.ForEach(Db::kLedger, prefix_bytes, [&](auto key, auto value) {
    const std::string expected_key = LedgerKey(check.committed);
    if (Text(key) != expected_key) {
      problem("ledger entry " + std::to_string(check.committed) + " is not batch " +
              std::to_string(check.committed) + " (a gap or a stray key)");
    } else if (Text(value) != LedgerValue(layout, check.committed)) {
      problem("ledger entry of batch " + std::to_string(check.committed) + " reads '" +
              Text(value) + "'");
    }
    ++check.committed;
    return Status::Ok();
  });
  if (!status.ok()) problem("reading the ledger: " + status.ToString());

  const std::uint64_t n = check.committed;
  for (std::uint16_t row = 0; row < layout.ring_rows; ++row) {
    // The newest committed batch that wrote this row, if any.
    std::optional<std::uint64_t> newest;
    if (row < n) newest = row + (n - 1 - row) / layout.ring_rows * layout.ring_rows;
    for (std::uint16_t col = 0; col < layout.tiles_per_batch; ++col) {
      const TileKey key{layout.scan, kPointsLayer, row, col};
      const std::string where = DescribeTileKey(key);
      const auto value = snapshot.Get(Db::kTiles, EncodeTileKey(key));
      if (!value.ok()) {
        problem(where + ": " + value.status().ToString());
        continue;
      }
      if (!value->has_value()) {
        if (newest) problem(where + " is missing; batch " + std::to_string(*newest) + " wrote it");
        continue;
      }
      if (!newest) {
        problem(where + " exists although no committed batch wrote it");
        continue;
      }
      const auto tile = DecodePointTile(**value);
      if (!tile.ok()) {
        problem(where + ": " + tile.status().ToString());
        continue;
      }
      const std::int64_t carried = tile->x.empty() ? -1 : tile->x[0];
      if (!SamePoints(*tile, BatchTile(layout, *newest, col)))
        problem(where + " does not hold batch " + std::to_string(*newest) +
                " (the newest committed batch of its row) but content carrying " +
                std::to_string(carried));
    }
  }
  const std::array<std::uint8_t, kTileKeySize> scan_key = EncodeTileKey({layout.scan, 0, 0, 0});
  status = snapshot.ForEach(Db::kTiles, std::span(scan_key).first(4), [&](auto key, auto) {
    ++check.tiles;
    const auto decoded = DecodeTileKey(key);
    if (!decoded.ok() || decoded->layer != kPointsLayer || decoded->tile_row >= layout.ring_rows ||
        decoded->tile_col >= layout.tiles_per_batch)
      problem("unexpected tile key in the scan");
    return Status::Ok();
  });
  if (!status.ok()) problem("reading the tiles: " + status.ToString());
  const std::uint64_t rows_written = std::min<std::uint64_t>(n, layout.ring_rows);
  if (check.tiles != rows_written * layout.tiles_per_batch)
    problem("the scan holds " + std::to_string(check.tiles) + " tiles, expected " +
            std::to_string(rows_written * layout.tiles_per_batch));
  return check;
}

}  // namespace asbuilt::testing
