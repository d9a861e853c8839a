// PerspectiveCamera: a pinhole view from the scanner's origin (seed 000 §3.2, Fig. 7), and how a
// region selected on the equirect image becomes one.
//
// Owns: pixel ↔ ray of a perspective image. The camera looks along
//   F = (cos p cos y, cos p sin y, sin p)       (yaw y = azimuth, pitch p = 90° − zenith)
// with image axes along decreasing azimuth and increasing zenith at the view centre,
//   R = (sin y, −cos y, 0),   D = (cos y sin p, sin y sin p, −cos p),
// i.e. as seen from the scanner, the orientation of every image (index/projection.hpp: zenith
// up, azimuth increasing to the left), so a region of the equirect image looks the same in its
// view, only rectified. R and D depend on yaw
// alone besides pitch, so the frame is defined at the poles too (pitch ±90°).
// Pixel position (x, y) (continuous; pixel centres at i + ½) has the ray
//   d = f·F + (x − W/2)·R + (y − H/2)·D,   f = (W/2) / tan(fov/2),
// fov the horizontal field of view. A pinhole maps 3D straight lines to straight lines (§3.2),
// and every ray goes through the scanner's origin, so a pixel's ray is a scan direction (§5.1).
// Thread-safety: immutable value type.
#pragma once

#include <cstdint>
#include <optional>

#include "index/projection.hpp"
#include "storage/status.hpp"

namespace asbuilt {

class PerspectiveCamera {
 public:
  // Angles in radians. kInvalidArgument unless width, height > 0, fov in [0.01°, 170°], pitch in
  // [−90°, 90°] and all finite.
  static Result<PerspectiveCamera> Create(double yaw, double pitch, double horizontal_fov,
                                          std::uint32_t width, std::uint32_t height);

  // The camera that shows the region [u0, u1] × [v0, v1] (continuous pixel coordinates) of the
  // equirect image `image`. u1 < u0 selects a region across the azimuth seam of a wrapping scan.
  // It looks at the region's centre and its field of view just holds the region's outline
  // (sampled along its edges). With width, height 0 the size follows the region: width = its
  // width in image pixels (at least 16), height from the outline's aspect. kInvalidArgument for
  // an empty or inverted region, one past the image, or one too wide for a pinhole (170°).
  static Result<PerspectiveCamera> FitRegion(const EquirectProjection& image, PixelPos corner0,
                                             PixelPos corner1, std::uint32_t width,
                                             std::uint32_t height);

  // The unit ray through image position `pixel`.
  Vec3 RayAt(PixelPos pixel) const;
  // The image position a direction projects to, or none at or behind the image plane.
  std::optional<PixelPos> PixelAt(const Vec3& direction) const;

  double yaw() const { return yaw_; }
  double pitch() const { return pitch_; }
  double horizontal_fov() const { return fov_; }
  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  double focal_pixels() const { return focal_; }
  const Vec3& forward() const { return forward_; }
  const Vec3& right() const { return right_; }
  const Vec3& down() const { return down_; }

 private:
  double yaw_ = 0, pitch_ = 0, fov_ = 0, focal_ = 1;
  std::uint32_t width_ = 0, height_ = 0;
  Vec3 forward_{}, right_{}, down_{};
};

}  // namespace asbuilt
