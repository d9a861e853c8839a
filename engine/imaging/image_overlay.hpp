// ImageOverlay: world-frame polylines (a model's outlines, seed 000 Fig 2b) drawn over a scan's
// separable image, so that a modeller sees at a glance what is modelled and what is not.
//
// Owns: projecting each polyline into the image (world → scanner by the scan's pose, the
// direction's angles, the projection's pixel), densified until consecutive pixels touch and
// broken where it wraps across the azimuth seam or leaves the image; the pixels per image row;
// painting a row. Memory: the pixels drawn (8 bytes each), not the image.
// Thread-safety: built once, then read-only (Paint may run on any thread).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "index/projection.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt {

using Polyline = std::vector<Vec3>;

class ImageOverlay {
 public:
  // `pixel_at` maps a direction in the scanner frame to the image's continuous pixel position.
  ImageOverlay(const ScanInfo& scan, std::uint32_t width, std::uint32_t height,
               const std::function<PixelPos(Angles)>& pixel_at,
               std::span<const Polyline> polylines);
  bool empty() const { return pixels_ == 0; }
  std::uint64_t pixels() const { return pixels_; }
  // Writes `colour` into the RGB row `row` (width × 3 bytes) at this row's overlay pixels.
  void Paint(std::uint32_t y, std::span<std::uint8_t> row,
             std::array<std::uint8_t, 3> colour) const;

 private:
  void Draw(const PixelPos& a, const PixelPos& b);
  std::uint32_t width_, height_;
  std::vector<std::vector<std::uint32_t>> columns_by_row_;  // sorted, unique after building
  std::uint64_t pixels_ = 0;
};

}  // namespace asbuilt
