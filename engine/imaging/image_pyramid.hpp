// WriteImagePyramid: a scan's reflectance image as web-map tiles, DIR/z/x/y.png, for map viewers.
//
// Owns: the pyramid, over the scan's extent only. The plan (PlanImagePyramid) finds, per zoom,
// the rectangle of tiles the scan's lattice covers (index/projection.hpp, web_map: x along
// azimuth from −180°, y Mercator from +85.05° latitude, 256-pixel tiles; columns wrap round the
// sphere), so that the work and the memory follow the scan, not the sphere. The deepest zoom is
// rendered from the grid over its rectangle, row band by row band through RenderSeparable; every
// coarser zoom is the 2 × 2 mean of the one below, built from the same stream (one band of 256
// rows of its rectangle per zoom in memory). Tiles are 8-bit grey + alpha: grey as the
// reflectance image (image_shading.hpp), alpha 255 where a return was sampled (a 2 × 2 mean
// covers what any of its four covers) and 0 elsewhere, so no-return cells and the sky outside the
// scan are transparent. Tiles that are entirely transparent are not written; viewers show such
// tiles as empty. A camera's cloud (a pinhole lattice) has no web map: its rows are not of one
// zenith, and its picture is its `image`.
// Thread-safety: each call reads its own snapshot; safe beside a writer.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/imaging/cell_window.hpp"
#include "engine/imaging/image_shading.hpp"
#include "engine/run/progress.hpp"
#include "index/projection.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct PyramidOptions {
  std::string directory;
  int max_zoom = -1;  // −1: the native zoom (pixels no wider than the grid's columns)
  Sampling sampling = Sampling::kNearest;
  std::optional<Percentiles> percentiles;
  std::uint32_t stretch_tiles = 0;  // as ImageOptions
  std::uint64_t memory_bytes = 1ull << 30;
  unsigned threads = 0;
};

// The tiles of one zoom that the scan's extent covers: columns x0, x0 + 1, … (count, modulo the
// 2^zoom columns of the sphere) by rows y0 .. y0 + rows − 1.
struct PyramidLevel {
  int zoom = 0;
  std::uint32_t x0 = 0, columns = 0, y0 = 0, rows = 0;
  std::uint64_t tiles() const { return std::uint64_t{columns} * rows; }
};

struct PyramidPlan {
  int max_zoom = 0;
  std::vector<PyramidLevel> levels;  // zoom 0 .. max_zoom
  std::uint64_t band_bytes = 0;      // the memory of the bands of 256 rows of every zoom
  std::uint64_t tiles() const;       // at most this many tiles (transparent ones are not written)
};

// The plan of the pyramid over the scan's extent. kInvalidArgument for a max_zoom outside
// [0, 16]; kUnsupported for a camera's cloud or a scan without angles; kInvalidArgument when the
// bands of the deepest zoom would take more than half of memory_bytes (the message names the
// deepest zoom that fits).
Result<PyramidPlan> PlanImagePyramid(const ScanInfo& scan, const PyramidOptions& options);

struct PyramidSummary {
  int max_zoom = 0;
  std::uint64_t tiles_written = 0;
  std::uint64_t peak_window_bytes = 0;
  Shading shading;
};

// The grid column and row (cell coordinates, NaN outside the scan's lattice) of the centre of each
// pixel of zoom `zoom`: columns of pixels x0, x0 + 1, … (modulo the level's width, so a range may
// cross the seam) and rows y0, y0 + 1, …; what the pyramid samples, and a tile served on demand
// (pyramid_tile.hpp) with it.
void PyramidCells(const ScanLattice& lattice, int zoom, std::uint64_t x0,
                  std::vector<double>& columns, std::uint64_t y0, std::vector<double>& rows);

// Writes the pyramid of `plan` (PlanImagePyramid of the same scan and options). kIoError when the
// directory or a tile cannot be written; others as RenderImage.
Result<PyramidSummary> WriteImagePyramid(const TileStore& store, const ScanInfo& scan,
                                         const PyramidOptions& options, const PyramidPlan& plan,
                                         ProgressReporter* progress);

}  // namespace asbuilt
