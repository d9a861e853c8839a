// Pick: the measured point of a scan in a given direction, and where that ray meets a base
// surface (seed 000 §5.1: "the coordinate (x, y, z) of pixel (i, j) lies on a straight line from
// the origin ... if the base surface of an object is given, the corresponding coordinate can be
// uniquely determined by calculating the intersection between the base surface and the line").
//
// Owns: the ray → cell → nearest valid cell search (within a small window of cells, nearest by
// the angle between the ray and the point's own direction), the scanner → world transform by the
// scan's pose, and ray–plane / ray–cylinder intersection.
// Thread-safety: each call reads its own snapshot; IntersectRay is a pure function.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

#include "engine/imaging/cell_window.hpp"
#include "index/projection.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// A base surface in the scanner frame.
struct BaseSurface {
  enum class Type : std::uint8_t { kPlane, kCylinder };
  Type type = Type::kPlane;
  Vec3 normal{0, 0, 1};  // plane: n · p + d = 0 (n normalised on parsing, d scaled alike)
  double d = 0;
  Vec3 point{};        // cylinder: a point of the axis,
  Vec3 axis{0, 0, 1};  // its unit direction,
  double radius = 1;   // and the radius
};

// "nx,ny,nz,d" → a plane n·p + d = 0; kInvalidArgument for a zero normal or non-numbers.
Result<BaseSurface> ParsePlane(std::string_view text);
// "px,py,pz,dx,dy,dz,r" → a cylinder; kInvalidArgument for a zero axis or r ≤ 0.
Result<BaseSurface> ParseCylinder(std::string_view text);

// The smallest t > 0 with t·ray on the surface (ray a unit vector from the scanner's origin), or
// none when the ray misses it.
std::optional<double> IntersectRay(const Vec3& ray, const BaseSurface& surface);

// World ← scanner by the scan's pose (row-major 4 × 4).
Vec3 ToWorld(const ScanInfo& scan, const Vec3& p);

struct PickResult {
  Vec3 ray{};  // unit, scanner frame
  Angles angles;
  CellPos ray_cell;                        // where the ray falls in the grid (continuous)
  std::optional<CellPoint> point;          // the nearest measured point within the window
  Vec3 world{};                            // the point in the world frame
  std::optional<double> surface_distance;  // along the ray to the base surface
  Vec3 surface_scanner{}, surface_world{};
};

inline constexpr int kMaxPickWindow = 64;

// The measured point nearest `ray` among the cells within `window` cells (Chebyshev, azimuth
// wrap included) of the ray's cell; none when they have no return. With `surface`, also the ray's
// intersection with it. kInvalidArgument for a zero ray or a window outside [0, 64]; kUnsupported
// for a scan without an angular lattice. `cells_cache`: decoded tiles shared with other calls
// (CellWindowOptions::shared_cache), or null.
Result<PickResult> Pick(const TileStore& store, const ScanInfo& scan, const Vec3& ray, int window,
                        const std::optional<BaseSurface>& surface,
                        TileCache* cells_cache = nullptr);

}  // namespace asbuilt
