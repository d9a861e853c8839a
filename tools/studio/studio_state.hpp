// StudioApi::State: what the studio's routes share — the archive, the options, the model
// functions, the shading of each scan and kind (one sampled pass, not one per tile or view), the
// tiles answered (a bounded cache, least recently used out; both dropped when a job has written),
// the tiles' decoded cells shared by views and picks (a TileCache of the memory budget's share),
// the archive's write stamp they were made at (LMDB's last transaction id: every request checks
// it, and a newer one — a CLI or job writing beside the studio — drops all three), the edit path
// (ApplyEdit answered as `asbuilt model ... --json` prints it) and the long jobs.
// Thread-safety: every member function may be called from many threads at once; the caches lock.
#pragma once

#include <atomic>
#include <cstdint>
#include <list>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <tuple>

#include "engine/api/model_calls.hpp"
#include "engine/imaging/image_shading.hpp"
#include "tools/studio/studio_api.hpp"
#include "tools/studio/studio_jobs.hpp"

namespace asbuilt::studio {

// The studio's stretch: percentiles from this many tiles spread over the scan (ComputeShading's
// sample_tiles), so the first image costs those tiles rather than a pass over the whole scan.
// Its tiles and views are `asbuilt tiles|view --stretch-tiles 256`'s.
inline constexpr std::uint32_t kStretchTiles = 256;

struct StudioApi::State {
  // The archive served; reads of a scan go to the store holding it (FindScan).
  const FederatedArchive& archive;
  TileStore& store;  // the archive's base: the feature model, edits and jobs that write
  StudioApiOptions options;
  api::ModelFunctions model;
  // One shading per scan and kind (kStretchTiles), computed once: the first request computes it
  // while the others for the same key wait (a page asks for a dozen tiles at once).
  struct ShadingEntry {
    std::mutex mutex;
    std::optional<Shading> shading;
  };
  std::mutex shading_mutex;
  std::map<std::pair<std::uint32_t, ImageKind>, std::shared_ptr<ShadingEntry>> shadings;

  // The tiles answered, least recently used first out past kTileCacheBytes: a coarse tile reads
  // every tile row of the scan its pixels cross (a zoom-2 tile a twelfth of the scan), so panning
  // back or switching kinds back answers from here. Kept as long as the shading is (the studio's
  // own edits write no points); an empty entry is a tile with no return (404).
  static constexpr std::size_t kTileCacheBytes = 64u << 20;
  using TileKey = std::tuple<std::uint32_t, ImageKind, int, std::uint32_t, std::uint32_t>;
  std::mutex tile_mutex;
  std::list<std::pair<TileKey, std::shared_ptr<const std::string>>> tile_lru;  // newest first
  std::map<TileKey, decltype(tile_lru)::iterator> tile_index;
  std::size_t tile_bytes = 0;

  // The cached tile of `key`, or null.
  std::shared_ptr<const std::string> CachedTile(const TileKey& key);
  // Caches a tile rendered after the stamp was `seen` (read before the render's snapshot); not
  // when the archive has been written since (stamp newer), so no stale tile comes back.
  void CacheTile(const TileKey& key, std::shared_ptr<const std::string> png, std::uint64_t seen);

  // The decoded cells of the tiles views and picks read (CellWindowOptions::shared_cache), of
  // StudioApiOptions::cells_cache_bytes.
  std::unique_ptr<TileCache> cells;

  // The archive's write stamp the caches hold (the last committed LMDB transaction seen).
  std::mutex stamp_mutex;  // one refresh at a time
  std::atomic<std::uint64_t> stamp{0};
  // Reads the archive's stamp (a read snapshot's transaction id: microseconds) and, when it is
  // newer than the caches', drops the shadings, the tiles and the cells. Every request calls it.
  Result<std::uint64_t> Refresh();

  // The shading of the scan `found` and `kind`, computed by the first caller.
  Result<Shading> ShadingOf(const FederatedArchive::Located& found, ImageKind kind);

  // An edit through ApplyEdit, answered as `asbuilt model ... --json` prints it, and the head.
  ApiAnswer Edit(const api::EditMaker& make);

  // The long jobs; last, so it is destroyed (its jobs cancelled and joined) first.
  std::unique_ptr<StudioJobs> jobs;
};

using State = StudioApi::State;

}  // namespace asbuilt::studio
