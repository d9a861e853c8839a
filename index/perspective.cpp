#include "index/perspective.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

namespace asbuilt {
namespace {

constexpr double kDegree = std::numbers::pi / 180;
constexpr double kMaxFov = 170 * kDegree;

double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

}  // namespace

Result<PerspectiveCamera> PerspectiveCamera::Create(double yaw, double pitch, double horizontal_fov,
                                                    std::uint32_t width, std::uint32_t height) {
  if (width == 0 || height == 0)
    return Status::InvalidArgument("a view needs a non-zero width and height");
  if (!std::isfinite(yaw) || !std::isfinite(pitch) || !std::isfinite(horizontal_fov))
    return Status::InvalidArgument("view angles must be finite");
  if (horizontal_fov < 0.01 * kDegree || horizontal_fov > kMaxFov)
    return Status::InvalidArgument("the field of view must be in [0.01°, 170°]");
  if (std::abs(pitch) > 90 * kDegree + 1e-12)
    return Status::InvalidArgument("the pitch must be in [-90°, 90°]");
  PerspectiveCamera camera;
  camera.yaw_ = yaw;
  camera.pitch_ = pitch;
  camera.fov_ = horizontal_fov;
  camera.width_ = width;
  camera.height_ = height;
  camera.focal_ = width / 2.0 / std::tan(horizontal_fov / 2);
  const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
  camera.forward_ = {cp * cy, cp * sy, sp};
  camera.right_ = {sy, -cy, 0};
  camera.down_ = {cy * sp, sy * sp, -cp};
  return camera;
}

Vec3 PerspectiveCamera::RayAt(PixelPos pixel) const {
  const double x = pixel.x - width_ / 2.0, y = pixel.y - height_ / 2.0;
  Vec3 d;
  for (int k = 0; k < 3; ++k)
    d[k] = focal_ * forward_[k] + x * right_[k] + y * down_[k];
  const double n = std::sqrt(Dot(d, d));
  return {d[0] / n, d[1] / n, d[2] / n};
}

std::optional<PixelPos> PerspectiveCamera::PixelAt(const Vec3& direction) const {
  const double z = Dot(direction, forward_);
  if (!(z > 1e-12 * std::sqrt(Dot(direction, direction)))) return std::nullopt;
  return PixelPos{width_ / 2.0 + focal_ * Dot(direction, right_) / z,
                  height_ / 2.0 + focal_ * Dot(direction, down_) / z};
}

Result<PerspectiveCamera> PerspectiveCamera::FitRegion(const EquirectProjection& image,
                                                       PixelPos corner0, PixelPos corner1,
                                                       std::uint32_t width, std::uint32_t height) {
  const double w = image.width(), h = image.height();
  const auto outside = [](double v, double n) { return !(v >= 0 && v <= n); };
  if (outside(corner0.x, w) || outside(corner1.x, w) || outside(corner0.y, h) ||
      outside(corner1.y, h))
    return Status::InvalidArgument("the region lies outside the " + std::to_string(image.width()) +
                                   " x " + std::to_string(image.height()) + " equirect image");
  double u0 = corner0.x, u1 = corner1.x;
  const double v0 = corner0.y, v1 = corner1.y;
  if (u1 < u0) {
    if (!image.lattice().wraps())
      return Status::InvalidArgument(
          "u1 < u0 crosses the azimuth seam of a scan that does not "
          "wrap");
    u1 += w;  // across the seam: the angles continue past the last column
  }
  if (!(u1 > u0) || !(v1 > v0))
    return Status::InvalidArgument("the region must have a positive width and height");
  const Angles centre = image.AnglesAt({(u0 + u1) / 2, (v0 + v1) / 2});
  const double pitch = std::numbers::pi / 2 - centre.zenith;
  if (std::abs(pitch) > 90 * kDegree)
    return Status::InvalidArgument("the region's centre lies beyond a pole");
  ASBUILT_ASSIGN_OR_RETURN(const PerspectiveCamera probe,
                           Create(centre.azimuth, pitch, 90 * kDegree, 2, 2));
  // The outline's extent on the image plane, as tangents of the off-axis angles.
  double tx = 0, ty = 0;
  constexpr int kSamples = 64;
  for (int i = 0; i <= kSamples; ++i) {
    const double s = static_cast<double>(i) / kSamples;
    const PixelPos outline[4] = {{u0 + s * (u1 - u0), v0},
                                 {u0 + s * (u1 - u0), v1},
                                 {u0, v0 + s * (v1 - v0)},
                                 {u1, v0 + s * (v1 - v0)}};
    for (const PixelPos& p : outline) {
      const Vec3 d = UnitDirection(image.AnglesAt(p));
      const double z = Dot(d, probe.forward_);
      if (!(z > std::cos(kMaxFov / 2)))
        return Status::InvalidArgument(
            "the region is too wide for a perspective view (more than "
            "170° from its centre's direction)");
      tx = std::max(tx, std::abs(Dot(d, probe.right_) / z));
      ty = std::max(ty, std::abs(Dot(d, probe.down_) / z));
    }
  }
  tx = std::max(tx, 1e-6);
  ty = std::max(ty, 1e-6);
  if (width == 0 || height == 0) {
    width = static_cast<std::uint32_t>(std::max(16.0, std::round(u1 - u0)));
    height = static_cast<std::uint32_t>(std::max(1.0, std::round(width * ty / tx)));
  }
  // Hold both extents: the horizontal one directly, the vertical one through the aspect.
  const double half = std::max(tx, ty * width / height);
  const double fov = 2 * std::atan(half);
  if (fov > kMaxFov)
    return Status::InvalidArgument("the region is too wide for a perspective view (170°)");
  return Create(centre.azimuth, pitch, fov, width, height);
}

}  // namespace asbuilt
