// ScanReader: the one way to read a scan's tiles — key building, fetching from one snapshot,
// checked decoding (engine/tiles/tile_decode.hpp), layer lookup by name, a decoded-tile cache
// with a recent front, and halo access. Every reader of the engine and the algorithms goes
// through it: the visitor scheduler, images and picking, meshes, exports, queries, detection.
//
// Owns: a snapshot (its own, from Open) or a borrowed one; the recent front (the last `recent`
// decoded tiles of each form, held in front of the cache so a walk that stays in a few tiles
// costs no cache lock); the memo of tiles that are not stored; the counts of tiles decoded.
// Decoded tiles live in a TileCache — its own, of `cache_bytes`, or one shared with other
// readers (the scheduler's threads share one) — keyed by tile and form: points (a DecodedPoints)
// and the derived forms readers build from stored tiles (MeshView's meshes with their incidence,
// SurfaceTiles' points with normals), from kFirstDerivedForm up.
// Memory: the cache's budget, plus the recent front (at most `recent` tiles of each form in use),
// plus what callers pin.
// Thread-safety: one thread per reader (a snapshot is used by one thread at a time). Readers over
// one store may run on many threads at once and share a cache. Keep a reader short-lived where
// this process writes to the store afterwards: its snapshot holds back a map growth.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <unordered_set>
#include <vector>

#include "engine/tiles/decoded_points.hpp"
#include "index/tile_grid.hpp"
#include "storage/archive_meta.hpp"
#include "storage/layer_tile.hpp"
#include "storage/tile_cache.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

class ScanReader {
 public:
  static constexpr TileForm kPointsForm = 0;
  static constexpr TileForm kFirstDerivedForm = 1;

  struct Options {
    // Decoded tiles are cached in `shared_cache` when given, else in a cache of this many bytes
    // of the reader's own (0: no cache, each tile decoded when asked for).
    std::uint64_t cache_bytes = 0;
    TileCache* shared_cache = nullptr;
    // Decoded tiles of each form held in front of the cache (0: none).
    std::size_t recent = 16;
  };

  // A reader with a snapshot of its own. kInvalidArgument for a scan whose grid is invalid.
  static Result<std::unique_ptr<ScanReader>> Open(const TileStore& store, const ScanInfo& scan,
                                                  Options options);
  // A reader over a snapshot, scan and grid the caller holds. REQUIRES: all three outlive the
  // reader; `grid` is the scan's.
  ScanReader(const ReadSnapshot& snapshot, const ScanInfo& scan, const TileGrid& grid,
             Options options);
  ~ScanReader();
  ScanReader(const ScanReader&) = delete;
  ScanReader& operator=(const ScanReader&) = delete;

  const ScanInfo& scan() const { return *scan_; }
  const TileGrid& grid() const { return *grid_; }
  const ReadSnapshot& snapshot() const { return *snapshot_; }

  // ---- the layer catalogue
  // The layer called `name`, or nullopt.
  Result<std::optional<LayerInfo>> FindLayer(std::string_view name) const;
  // The layer called `name` of kind `kind`: kNotFound ("layer 'normals' does not exist in this
  // archive (run asbuilt normals first)", with `missing_hint` in the parentheses when given)
  // or kInvalidArgument when it is of another kind.
  Result<LayerInfo> RequireLayer(std::string_view name, LayerKind kind,
                                 std::string_view missing_hint = {}) const;
  // Row-major tile indices of the tiles of `layer` present in this scan.
  Result<std::vector<bool>> PresentTiles(std::uint16_t layer) const;

  // ---- stored tiles, uncached (one-pass readers: exports, queries, streams)
  // The stored blob of (layer, tile), or nullopt when none is stored; valid while the snapshot.
  Result<std::optional<std::span<const std::uint8_t>>> Blob(std::uint16_t layer,
                                                            TileCoord tile) const;
  // The point tile, decoded and checked; nullopt for a tile without returns (not stored).
  Result<std::optional<PointTile>> ReadPoints(TileCoord tile) const;
  // The tile of value layer `layer` for a tile of `points` points: kNotFound naming the layer
  // and the tile (and `missing_hint`, e.g. "run asbuilt normals") when it is not stored.
  Result<LayerTile> ReadValues(const LayerInfo& layer, TileCoord tile, std::uint32_t points,
                               std::string_view missing_hint = {}) const;

  // ---- decoded tiles, cached
  // The decoded point tile, or nullptr for a tile without returns.
  Result<std::shared_ptr<const DecodedPoints>> Points(TileCoord tile);
  // The tiles of HaloTiles(grid, tile, halo) (coords replaced), each decoded or nullptr where a
  // tile has no points (tiles replaced, parallel to coords).
  Status Halo(TileCoord tile, int halo, std::vector<TileCoord>& coords,
              std::vector<std::shared_ptr<const DecodedPoints>>& tiles);
  // A derived form of (layer, tile): from the recent front or the cache, else built by `build`
  // (which returns nullptr when the tile is not stored) and cached. REQUIRES: kFirstDerivedForm
  // <= form < kTileForms, one meaning per form for all readers of a shared cache.
  using Build = std::function<Result<TileHandle>()>;
  Result<TileHandle> Derived(TileForm form, std::uint16_t layer, TileCoord tile,
                             const Build& build);

  // ---- counters
  // Tiles decoded (not found in the recent front or the cache) in `form`.
  std::uint64_t decoded(TileForm form) const { return decoded_[form]; }
  CacheCounters cache_counters() const;
  // Every tile decoded in any form, sorted (row, column).
  std::vector<TileCoord> TouchedTiles() const;

 private:
  struct Owned;
  struct Recent {
    std::uint64_t slot = UINT64_MAX;  // (layer << 32) | row-major tile index
    TileHandle tile;
  };
  ScanReader(std::unique_ptr<Owned> owned, Options options);
  Result<TileHandle> Cached(TileForm form, std::uint16_t layer, TileCoord tile, const Build& build);

  std::unique_ptr<Owned> owned_;  // Open's snapshot, scan and grid
  const ReadSnapshot* snapshot_ = nullptr;
  const ScanInfo* scan_ = nullptr;
  const TileGrid* grid_ = nullptr;
  std::unique_ptr<TileCache> own_cache_;
  TileCache* cache_ = nullptr;
  std::size_t recent_size_ = 0;
  std::array<std::vector<Recent>, kTileForms> recent_;
  std::unordered_set<std::uint64_t> absent_[kTileForms];
  std::array<std::uint64_t, kTileForms> decoded_{};
  std::unordered_set<std::uint32_t> touched_;
};

}  // namespace asbuilt
