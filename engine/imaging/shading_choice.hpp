// ChooseShading: the one place a render's shading is chosen. `asbuilt image`, `view` and `tiles`,
// the query API's image and view calls, and the browser studio's tiles and views all take it
// from here: the shading the caller gives (computed once and kept: the studio's), else the stored
// overview's (stored_overview.hpp) where the stretch asked for is the one the overview was
// rendered with — the default percentiles over kOverviewStretchTiles sampled tiles — and the
// overview is current (the same numbers, read instead of a pass over 256 tiles), else
// ComputeShading's pass (image_shading.hpp).
// Thread-safety: a free function; it reads its own snapshots.
#pragma once

#include <cstdint>
#include <optional>

#include "engine/imaging/image_shading.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// `sample_tiles` as ComputeShading's (0: every tile).
Result<Shading> ChooseShading(const TileStore& store, const ScanInfo& scan, ImageKind kind,
                              const std::optional<Shading>& given,
                              const std::optional<Percentiles>& percentiles, unsigned threads,
                              std::uint32_t sample_tiles);

}  // namespace asbuilt
