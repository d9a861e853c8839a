#include "engine/imaging/image_overlay.hpp"

#include <algorithm>
#include <cmath>

namespace asbuilt {
namespace {

// The point in the scanner frame: pose⁻¹ · p (the pose is rigid, world ← scanner, row major).
Vec3 ToScanner(const ScanInfo& scan, const Vec3& p) {
  const auto& m = scan.pose;
  const double d[3] = {p[0] - m[3], p[1] - m[7], p[2] - m[11]};
  return {m[0] * d[0] + m[4] * d[1] + m[8] * d[2], m[1] * d[0] + m[5] * d[1] + m[9] * d[2],
          m[2] * d[0] + m[6] * d[1] + m[10] * d[2]};
}

Vec3 Lerp(const Vec3& a, const Vec3& b, double t) {
  return {a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])};
}

}  // namespace

ImageOverlay::ImageOverlay(const ScanInfo& scan, std::uint32_t width, std::uint32_t height,
                           const std::function<PixelPos(Angles)>& pixel_at,
                           std::span<const Polyline> polylines)
    : width_(width), height_(height), columns_by_row_(height) {
  auto project = [&](const Vec3& world) {
    const Vec3 local = ToScanner(scan, world);
    return pixel_at(AnglesOf(local));
  };
  for (const Polyline& line : polylines) {
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      // Subdivide the segment until consecutive pixels are at most a pixel apart (a straight edge
      // is a curve in an angular image); a jump over half the width is the seam: not drawn.
      std::vector<Vec3> stack = {line[i + 1]};
      Vec3 from = line[i];
      PixelPos from_pixel = project(from);
      int guard = 0;
      while (!stack.empty() && ++guard < 1 << 20) {
        const Vec3 to = stack.back();
        const PixelPos to_pixel = project(to);
        const double dx = to_pixel.x - from_pixel.x, dy = to_pixel.y - from_pixel.y;
        const double span = std::max(std::abs(dx), std::abs(dy));
        const double step = std::hypot(to[0] - from[0], to[1] - from[1], to[2] - from[2]);
        if (span > 1.0 && step > 1e-6) {
          stack.push_back(Lerp(from, to, 0.5));
          continue;
        }
        if (std::abs(dx) < 0.5 * width_) Draw(from_pixel, to_pixel);
        from = to;
        from_pixel = to_pixel;
        stack.pop_back();
      }
    }
  }
  for (auto& columns : columns_by_row_) {
    std::sort(columns.begin(), columns.end());
    columns.erase(std::unique(columns.begin(), columns.end()), columns.end());
    pixels_ += columns.size();
  }
}

void ImageOverlay::Draw(const PixelPos& a, const PixelPos& b) {
  for (const PixelPos& p : {a, b}) {
    if (!(p.x >= 0 && p.y >= 0 && p.x < width_ && p.y < height_)) continue;
    columns_by_row_[static_cast<std::uint32_t>(p.y)].push_back(static_cast<std::uint32_t>(p.x));
  }
}

void ImageOverlay::Paint(std::uint32_t y, std::span<std::uint8_t> row,
                         std::array<std::uint8_t, 3> colour) const {
  if (y >= height_) return;
  for (std::uint32_t x : columns_by_row_[y])
    std::copy(colour.begin(), colour.end(), row.begin() + 3 * std::size_t{x});
}

}  // namespace asbuilt
