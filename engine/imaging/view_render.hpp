// RenderView: a perspective image of a scan seen from its scanner (seed 000 §3.2), with its pick
// map.
//
// Owns: casting every pixel's ray (PerspectiveCamera) into the scan's grid (θ = atan2(y, x),
// φ = acos(z/r) → cell), sampling it nearest or bilinear, and streaming the PNG and the pick map
// band by band: a band of output rows reads only the tiles its rays fall in.
// Pick map (seed 000 §5.1: a pixel's 3D point), all little-endian:
//   offset 0  char[8]  "ASBPICK\0"
//          8  u32      version (1)
//         12  u32      width
//         16  u32      height
//         20  u32      scan id
//         24  f64      yaw, degrees
//         32  f64      pitch, degrees
//         40  f64      horizontal field of view, degrees
//         48  width × height records, row-major from the top-left pixel, of f32 x, y, z: the
//             pixel's point in the scanner frame, metres; NaN NaN NaN where its ray has none.
// The point is the measured point of the nearest cell (nearest sampling), or the point at the
// bilinearly interpolated range along the pixel's own ray (bilinear; neighbours across a depth
// edge are left out, see CellWindow::Sample).
// Thread-safety: each call reads its own snapshot; safe beside a writer.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/imaging/cell_window.hpp"
#include "engine/imaging/image_shading.hpp"
#include "engine/run/progress.hpp"
#include "index/perspective.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

inline constexpr char kPickMapMagic[8] = {'A', 'S', 'B', 'P', 'I', 'C', 'K', '\0'};
inline constexpr std::uint32_t kPickMapVersion = 1;
inline constexpr std::size_t kPickMapHeaderBytes = 48;

struct ViewOptions {
  ImageKind kind = ImageKind::kReflectance;
  Sampling sampling = Sampling::kNearest;
  std::optional<Percentiles> percentiles;
  std::uint32_t stretch_tiles = 0;  // as ImageOptions
  std::optional<Shading> shading;   // as ImageOptions
  std::string output;               // PNG
  std::string pick_map;             // empty: none
  std::uint64_t memory_bytes = 1ull << 30;
  unsigned threads = 0;
  // Decoded cells shared with other renders (CellWindowOptions::shared_cache; the studio's).
  TileCache* cells_cache = nullptr;
  // World polylines drawn over the view (the image is then RGB), as ImageOptions::overlay.
  std::vector<std::vector<Vec3>> overlay;
  std::array<std::uint8_t, 3> overlay_colour{255, 40, 40};
};

struct ViewSummary {
  std::uint64_t pixels_with_point = 0;  // pixels whose ray met a return (a pick-map point)
  std::uint64_t overlay_pixels = 0;     // pixels the overlay drew
  std::uint64_t tiles_read = 0;
  std::uint64_t tiles_from_cache = 0;  // of tiles_read, those cells_cache held
  std::uint64_t peak_window_bytes = 0;
  Shading shading;
};

// Errors as RenderImage; both files are removed when it fails.
Result<ViewSummary> RenderView(const TileStore& store, const ScanInfo& scan,
                               const PerspectiveCamera& camera, const ViewOptions& options,
                               ProgressReporter* progress);

}  // namespace asbuilt
