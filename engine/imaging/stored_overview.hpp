// The stored overview: the coarse zooms of a scan's web-map pyramid (zoom 0 .. kOverviewMaxZoom),
// rendered once per scan and image kind and kept in the archive (storage/overview_blob.hpp), so
// that the first screen of a map viewer (the browser studio's dozen zoom-2 tiles, which between
// them sample the whole scan) costs a few reads instead of a decode of the scan.
//
// Owns: what an overview is and when it may stand in for a render. Its tiles are the on-demand
// tiles (pyramid_tile.hpp RenderPyramidTile, nearest sampling) of the shading the browser studio
// uses — percentiles of kOverviewStretchTiles tiles (ComputeShading's sample_tiles) — so a stored
// tile is byte for byte the tile rendered now; tiles without a return are not stored (and are
// none). The head (written last, in the same transaction as the tiles) records the format
// version, the kind, the shading, the zooms and the stamp of what the image shows: for
// reflectance, range and colour the scan's grid and point statistics (a re-ingest changes them;
// ingest also deletes the overview with the scan's data), for the kinds of a derived layer the
// layer's job record (engine/tiles/layer_job_record.hpp), complete — a rerun of another job, or
// a layer being rewritten, no longer matches. A tile is served from the overview only when the
// head's version is known, its stamp is the current one and its shading is the one asked for;
// else the caller renders (RenderPyramidTile does this itself).
// Thread-safety: each call reads its own snapshot; WriteStoredOverview is a write (the caller
// holds the archive's lock, engine/run/archive_lock.hpp).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "engine/imaging/image_shading.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

inline constexpr int kOverviewMaxZoom = 3;  // 0..3: 85 tiles at most over the whole sphere
inline constexpr std::uint32_t kOverviewStretchTiles = 256;
inline constexpr std::uint32_t kOverviewFormatVersion = 1;

struct OverviewOptions {
  int max_zoom = kOverviewMaxZoom;  // the deepest stored zoom (no deeper than the pyramid's)
  std::uint64_t memory_bytes = 256ull << 20;
  unsigned threads = 0;
};

struct OverviewSummary {
  int max_zoom = 0;
  std::uint64_t tiles = 0, bytes = 0;  // tiles stored (with a return) and their PNG bytes
  Shading shading;
};

// Renders the overview of `kind` and stores it in place of the one there. kUnsupported for a
// camera's cloud; kNotFound without the kind's layer; kBadInput when that layer is not complete;
// others as RenderPyramidTile and the store.
Result<OverviewSummary> WriteStoredOverview(TileStore& store, const ScanInfo& scan, ImageKind kind,
                                            const OverviewOptions& options);

// The stored tile zoom/x/y for `shading` (nearest sampling): nullopt when the overview cannot
// answer (none stored, another version, stamp or shading, a zoom it does not hold); else the
// tile's PNG, or an empty vector for a tile with no return. kCorruption for a stored value that
// does not decode.
Result<std::optional<std::vector<std::uint8_t>>> StoredOverviewTile(const TileStore& store,
                                                                    const ScanInfo& scan,
                                                                    const Shading& shading,
                                                                    int zoom, std::uint32_t x,
                                                                    std::uint32_t y);

// The shading the overview of `kind` was rendered with — ComputeShading(kind, the default
// stretch, kOverviewStretchTiles) of the scan as it is now — when the stored overview is current
// (its version known, its stamp the current one); nullopt otherwise. A viewer that would compute
// that shading for its first tile reads it here instead (a pass over 256 tiles saved).
Result<std::optional<Shading>> StoredOverviewShading(const TileStore& store, const ScanInfo& scan,
                                                     ImageKind kind);

}  // namespace asbuilt
