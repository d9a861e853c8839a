// RenderImage: a scan's equirect or Mercator image (seed 000 §3.1) as a PNG, streamed.
//
// Owns: rendering any separable projection (image column ↔ grid column, image row ↔ grid row)
// band by band: the grid rows an image band needs are read a tile row at a time (a CellWindow
// holding at most two tile rows of the scan), rendered in parallel, and handed on row by row, so
// memory is a few tile rows and one band of the output whatever the image size. RenderImage
// streams the rows into a PNG (grey; RGB for normals), no-return cells in kNoReturnPixel.
// Thread-safety: each call reads its own snapshot; safe beside a writer.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/imaging/cell_window.hpp"
#include "engine/imaging/image_shading.hpp"
#include "engine/run/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

enum class ImageProjection : std::uint8_t { kEquirect, kMercator };
// "equirect" | "mercator"; kInvalidArgument otherwise.
Result<ImageProjection> ParseImageProjection(std::string_view name);

struct ImageSize {
  std::uint32_t width = 0, height = 0;
};
// "WxH" with 1 ≤ W, H ≤ 65536; kInvalidArgument otherwise.
Result<ImageSize> ParseImageSize(std::string_view text);
// The size an image of `scan` has when none is asked for: one pixel per grid column and the
// rows that keep the angular aspect (a pixel as tall in zenith as it is wide in azimuth), so a
// scan with a finer vertical than horizontal step is not stretched. The grid's size for a scan
// without angular steps. Images, picks and the API all default to it.
ImageSize DefaultImageSize(const ScanInfo& scan);

// The rows of one band of a separable image, handed over in order: row y, its bytes.
using RowSink = std::function<Status(std::uint32_t y, std::span<const std::uint8_t> row)>;

struct SeparableImage {
  std::span<const double> columns;  // grid column of each image column's centre (NaN: none)
  std::span<const double> rows;     // grid row of each image row's centre (NaN: none)
  bool alpha = false;               // append an alpha byte: 255 with a value, 0 without
};

// Renders every row of `image` from `window`'s channel `channel` and passes them to `sink` in
// order. Rows should run monotonically through the grid (each tile row is then read once).
Status RenderSeparable(CellWindow& window, std::size_t channel, const Shading& shading,
                       Sampling sampling, const SeparableImage& image, unsigned threads,
                       const RowSink& sink, ProgressReporter* progress);

struct ImageOptions {
  ImageKind kind = ImageKind::kReflectance;
  ImageProjection projection = ImageProjection::kEquirect;
  ImageSize size;  // 0 × 0: DefaultImageSize
  Sampling sampling = Sampling::kNearest;
  std::optional<Percentiles> percentiles;
  // The percentiles from at most this many tiles (ComputeShading's sample_tiles; 0: every tile).
  std::uint32_t stretch_tiles = 0;
  // A shading computed before for this scan, kind, percentiles and stretch_tiles: the image uses
  // it instead of a pass of its own (a server that renders many images of one scan).
  std::optional<Shading> shading;
  double max_latitude_deg = 85;  // Mercator clamp
  std::string output;
  std::uint64_t memory_bytes = 1ull << 30;
  unsigned threads = 0;
  // Polylines in the world frame drawn over the image in `overlay_colour` (the image is then
  // RGB): a model's outlines (engine/imaging/image_overlay.hpp).
  std::vector<std::vector<Vec3>> overlay;
  std::array<std::uint8_t, 3> overlay_colour{255, 40, 40};
};

struct ImageSummary {
  ImageSize size;
  Shading shading;
  std::uint64_t tiles_read = 0;
  std::uint64_t peak_window_bytes = 0;  // decoded tiles resident at once, at most
  std::uint64_t overlay_pixels = 0;     // pixels the overlay drew
};

// kNotFound naming the layer for normals/confidence without a `normals` layer; kUnsupported for
// a scan without an angular lattice; kIoError when the PNG cannot be written (the partial file is
// removed); kCorruption for a tile that does not decode.
Result<ImageSummary> RenderImage(const TileStore& store, const ScanInfo& scan,
                                 const ImageOptions& options, ProgressReporter* progress);

}  // namespace asbuilt
