// RenderPyramidTile: one z/x/y tile of a scan's web-map pyramid (image_pyramid.hpp), rendered on
// demand from the grid for map viewers that ask for the tiles they show (the browser studio):
// a request costs the tile rows of the scan its 256 rows cross, except at the coarse zooms a
// stored overview holds (stored_overview.hpp: the same tiles, rendered once and kept).
//
// Owns: the on-demand tile. Its pixels sample the grid at their centres exactly as the pyramid's
// deepest zoom does (PyramidCells, RenderSeparable, the same shading), so at the pyramid's deepest
// zoom a tile is byte for byte the PNG `asbuilt tiles` writes there. Coarser zooms sample the grid
// at their own pixel centres instead of averaging the finer zoom (which would render the whole
// finer level for one coarse tile). Every image kind: reflectance and range as grey + alpha,
// normals, colour and labels as RGB + alpha (alpha 255 where a return was sampled, 0 elsewhere).
// Thread-safety: each call reads its own snapshot; safe beside a writer.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "engine/imaging/image_shading.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct PyramidTileRequest {
  int zoom = 0;
  std::uint32_t x = 0, y = 0;
  Sampling sampling = Sampling::kNearest;
  std::uint64_t memory_bytes = 256ull << 20;
  unsigned threads = 0;
  // Answer from the scan's stored overview (stored_overview.hpp) where it holds this zoom, kind
  // and shading (nearest sampling): the same bytes, read instead of rendered.
  bool stored_overview = true;
};

// The tile's PNG, or nullopt when no pixel of it holds a return (the pyramid writes no such
// tile). `shading` is ComputeShading's for the scan and the kind (callers keep it: it costs a pass
// over the scan). kInvalidArgument for a zoom outside 0..16 or x, y outside the level, bilinear
// labels; kUnsupported for a camera's cloud; others as RenderImage.
Result<std::optional<std::vector<std::uint8_t>>> RenderPyramidTile(
    const TileStore& store, const ScanInfo& scan, const Shading& shading,
    const PyramidTileRequest& request);

// The PNG of a rendered tile — kTileSize² pixels of `pixel_bytes` (grey or RGB, then alpha),
// row-major — with the pyramid's writer and compression, or nullopt when no pixel's alpha is
// set (no such tile is written). What RenderPyramidTile answers for those pixels.
Result<std::optional<std::vector<std::uint8_t>>> EncodePyramidTile(
    std::span<const std::uint8_t> pixels, int pixel_bytes);

}  // namespace asbuilt
