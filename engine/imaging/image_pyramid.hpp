// WriteImagePyramid: a scan's reflectance image as web-map tiles, DIR/z/x/y.png, for map viewers.
//
// Owns: the pyramid. The deepest zoom is rendered from the grid in the web-map projection of the
// sphere (index/projection.hpp, web_map: x along azimuth from −180°, y Mercator from +85.05°
// latitude, 256-pixel tiles), row band by row band through RenderSeparable; every coarser zoom is
// the 2 × 2 mean of the one below, built from the same stream (one band of 256 rows per zoom in
// memory). Tiles are 8-bit grey + alpha: grey as the reflectance image (image_shading.hpp),
// alpha 255 where a return was sampled (a 2 × 2 mean covers what any of its four covers) and 0
// elsewhere, so no-return cells and the sky outside the scan are transparent. Tiles that are
// entirely transparent are not written; viewers show such tiles as empty.
// Thread-safety: each call reads its own snapshot; safe beside a writer.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "engine/imaging/cell_window.hpp"
#include "engine/imaging/image_shading.hpp"
#include "engine/run/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct PyramidOptions {
  std::string directory;
  int max_zoom = -1;  // −1: the native zoom (pixels no wider than the grid's columns)
  Sampling sampling = Sampling::kNearest;
  std::optional<Percentiles> percentiles;
  std::uint64_t memory_bytes = 1ull << 30;
  unsigned threads = 0;
};

struct PyramidSummary {
  int max_zoom = 0;
  std::uint64_t tiles_written = 0;
  std::uint64_t peak_window_bytes = 0;
  Shading shading;
};

// kInvalidArgument for a max_zoom outside [0, 16]; kIoError when the directory or a tile cannot
// be written; others as RenderImage.
Result<PyramidSummary> WriteImagePyramid(const TileStore& store, const ScanInfo& scan,
                                         const PyramidOptions& options, ProgressReporter* progress);

}  // namespace asbuilt
