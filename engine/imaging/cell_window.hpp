// CellWindow: the cells of a few tiles of one scan, decoded into dense per-cell arrays, for the
// renderers and picking that sample a scan's grid at arbitrary cell positions.
//
// Owns: reading the tiles a caller asks for from one snapshot (decoding them in parallel), the
// dense channels built from them — NaN in the first component where a cell has no return — and
// dropping every tile no longer asked for, so memory is the tiles in use and never the scan;
// with a shared cache (CellWindowOptions::shared_cache) the cells of each tile decoded, kept for
// the next windows over the same tiles (the studio's views and picks: decoding was half a view).
// Channels: log intensity ln(max(q, 1)/65535) of the stored 16-bit intensity q (seed 000 §1),
// range (stored, else |xyz|), the normal (3) and confidence of the `normals` layer, the
// scanner-frame position (3), the stored colour (3), the primitive id of `detect`'s `labels`
// layer (as a float: exact to 2^24 ids; 0 = unlabelled), the region id of `segment`'s `regions`
// layer (the same) and the distance K of the `distance`
// layer (metres; NaN where the point is no mesh vertex). The channels kept in value layers are
// read through one table (LayerChannelSource in the .cpp): which layer, which of its channels,
// what to run when it is missing. Nearest and bilinear sampling at a
// continuous cell position. Thread-safety: Keep*/Load are for one thread; the const accessors and
// Sample may then be called from any number of threads until the next Keep*. Windows on many
// threads may share one cache (TileCache locks).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/tiles/scan_reader.hpp"
#include "index/projection.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_cache.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// kColour: the stored RGB as 0..255 floats (no value in a scan without colour). kLabel: the
// `labels` layer's primitive id. kDistance: the `distance` layer's K. kRegion: the region id of
// `segment`'s `regions` layer (as kLabel, a float).
enum class CellChannel : std::uint8_t {
  kLogIntensity,
  kRange,
  kNormal,
  kConfidence,
  kPosition,
  kColour,
  kLabel,
  kDistance,
  kRegion
};
inline constexpr std::size_t kCellChannelCount = 9;
int ChannelComponents(CellChannel channel);

enum class Sampling : std::uint8_t { kNearest, kBilinear };
// "nearest" | "bilinear"; kInvalidArgument otherwise.
Result<Sampling> ParseSampling(std::string_view name);

// Everything stored about one cell with a return (CellWindow::Point).
struct CellPoint {
  CellCoord cell;
  Vec3 position{};  // scanner frame, metres
  double range = 0;
  float intensity = 0;  // 0..1
  std::uint8_t flags = 0;
};

struct CellWindowOptions {
  std::vector<CellChannel> channels;  // dense channels to build
  // Bilinear sampling blends only cells on the nearest cell's surface; that needs kRange, which
  // is then added. Without it (nearest sampling needs none) bilinear blends every valid cell.
  bool surface_guard = true;
  bool keep_points = false;  // keep the decoded PointTiles for Point()
  std::uint64_t budget_bytes = 1ull << 30;
  unsigned threads = 0;  // decoding threads; 0 = all cores
  // Decoded cells shared with other windows over the same store (null: each window decodes its
  // own): per tile, every channel (and the points) some window built, taken from here when
  // present, decoded and added when not. The cache's owner drops it when the archive is written
  // (TileCache::Invalidate with the commit's transaction id, then Clear: a window reading an
  // older snapshot then adds nothing). Form kCellWindowForm of the cache's tiles.
  TileCache* shared_cache = nullptr;
};
// The cache form of a CellWindow's decoded cells (ScanReader's derived forms are 1 and 2).
inline constexpr TileForm kCellWindowForm = 3;

class CellWindow {
 public:
  // kNotFound naming the layer (and the command that writes it) when a channel needs a value
  // layer the scan has not; kBadInput when `labels` or `regions` was not written to the end.
  static Result<std::unique_ptr<CellWindow>> Open(const TileStore& store, const ScanInfo& scan,
                                                  CellWindowOptions options);
  ~CellWindow();
  CellWindow(const CellWindow&) = delete;
  CellWindow& operator=(const CellWindow&) = delete;

  // Makes exactly these tiles (any order, duplicates allowed) resident, reading those missing and
  // dropping the rest. kUnsupported when they would exceed the byte budget; kCorruption /
  // kNotFound for a tile that does not decode or a layer tile that is missing.
  Status Keep(std::span<const TileCoord> tiles);
  // Keep() of every tile of tile rows [first, last].
  Status KeepTileRows(std::uint32_t first, std::uint32_t last);
  // Adds the tiles around cell position `cell` that Sample needs (the nearest cell and, for
  // bilinear, the 2 × 2 block) to `tiles`; nothing outside the grid.
  void TilesFor(CellPos cell, Sampling sampling, std::vector<TileCoord>& tiles) const;

  // The dense values of `channel` (an index into the channels) at `cell`, or nullptr when the
  // cell has no return (or no value in the layer). REQUIRES: the cell's tile is resident.
  const float* Values(CellCoord cell, std::size_t channel) const;
  // The dense values of `channel` along grid row `row` of tile column `tile_col` (the tile's
  // width × components floats, NaN without a return), or nullptr when that tile is not resident.
  const float* RowValues(std::uint32_t row, std::uint32_t tile_col, std::size_t channel) const;
  // The stored point of a cell, or none without a return. REQUIRES: keep_points, tile resident.
  std::optional<CellPoint> Point(CellCoord cell) const;

  // Samples channel `channel` at a continuous cell position into out[0..components). Nearest:
  // the nearest cell's values. Bilinear: valid only where the nearest cell is (so no-return areas
  // keep their outline), the weighted mean of the 2 × 2 block's cells that have a value and lie
  // on the nearest cell's surface (range within max(5 cm, 2 %), with surface_guard), weights
  // renormalised. False
  // (out untouched) where there is no value.
  bool Sample(CellPos cell, Sampling sampling, std::size_t channel, float* out) const;

  std::size_t channel_index(CellChannel channel) const;  // REQUIRES: one of the channels
  const std::vector<CellChannel>& channels() const { return options_.channels; }
  const ScanLattice* lattice() const { return lattice_ ? &*lattice_ : nullptr; }
  const TileGrid& grid() const { return grid_; }
  const ScanInfo& scan() const { return scan_; }
  std::uint64_t resident_bytes() const { return resident_bytes_; }
  std::uint64_t peak_bytes() const { return peak_bytes_; }
  std::uint64_t tiles_read() const { return tiles_read_; }
  // Tiles whose cells came from the shared cache rather than decoding (a part of tiles_read).
  std::uint64_t tiles_from_cache() const { return tiles_from_cache_; }

 private:
  struct Slot;
  CellWindow(std::unique_ptr<ScanReader> reader, CellWindowOptions options);
  const Slot* SlotOf(std::uint32_t tile_row, std::uint32_t tile_col) const;
  // The slot of tile t from the shared cache's entry, or null when the entry lacks a channel or
  // the points this window needs.
  std::unique_ptr<Slot> SlotFromEntry(TileCoord t, const CachedTile* entry,
                                      std::size_t per_cell) const;
  // Reads and decodes `missing` (entries: their cache entries or null), caching what it built.
  Status Decode(std::span<const TileCoord> missing, std::span<const TileHandle> entries,
                std::size_t per_cell, std::vector<std::unique_ptr<Slot>>& loaded);
  // One tile's slot: the entry's channels where it has them, the rest decoded from the blobs.
  Result<std::unique_ptr<Slot>> BuildSlot(
      TileCoord t, std::optional<std::span<const std::uint8_t>> blob,
      std::span<const std::optional<std::span<const std::uint8_t>>> layer_blobs,
      const CachedTile* entry, std::size_t per_cell) const;
  // Scatters the decoded tile's values into the channels to build (built[ch] non-empty).
  Status FillChannels(TileCoord t, const PointTile& tile,
                      std::span<const std::optional<std::span<const std::uint8_t>>> layer_blobs,
                      std::vector<std::vector<float>>& built) const;

  ScanInfo scan_;
  CellWindowOptions options_;
  TileGrid grid_;
  std::optional<ScanLattice> lattice_;
  std::unique_ptr<ScanReader> reader_;  // the window's snapshot
  struct OpenLayer;
  std::vector<OpenLayer> layers_;  // the value layers the channels read, each once
  std::size_t range_channel_ = 0;
  bool has_range_ = false;
  // Resident tiles: rows_[i] is tile row first_row_ + i, one entry per tile column.
  std::uint32_t first_row_ = 0;
  std::vector<std::vector<std::unique_ptr<Slot>>> rows_;
  std::uint64_t resident_bytes_ = 0, peak_bytes_ = 0, tiles_read_ = 0, tiles_from_cache_ = 0;
};

}  // namespace asbuilt
