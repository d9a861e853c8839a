// PixelRay: the scan direction under a pixel of one of a scan's images (seed 000 §5.1: a pixel's
// 3D point lies on the ray from the scanner through it), for picking by pixel.
//
// Owns: which image a pixel belongs to (equirect, Mercator or a perspective view) and the ray
// through its centre, shared by `asbuilt pick --pixel` and the query API's pick.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <string_view>

#include "index/projection.hpp"
#include "storage/archive_meta.hpp"
#include "storage/status.hpp"

namespace asbuilt {

enum class PickImage : std::uint8_t { kEquirect, kMercator, kView };
// "equirect" | "mercator" | "view"; kInvalidArgument otherwise.
Result<PickImage> ParsePickImage(std::string_view name);

struct PixelRaySpec {
  double u = 0, v = 0;  // pixel column and row
  PickImage image = PickImage::kEquirect;
  std::uint32_t width = 0, height = 0;  // 0 × 0: the scan's grid (equirect, Mercator only)
  double yaw_deg = 0, pitch_deg = 0, fov_deg = 0;  // the view's camera (kView)
};

// The unit scanner-frame ray through (u + ½, v + ½), the centre of pixel (u, v). kInvalidArgument
// for a pixel outside the image or a view without its size or camera; kUnsupported for a scan
// without an angular lattice (equirect, Mercator).
Result<Vec3> PixelRay(const ScanInfo& scan, const PixelRaySpec& spec);

}  // namespace asbuilt
