// Primitive: the base surfaces of seed 000 §4.3 — plane, cylinder, cone, sphere and torus — and
// their geometry.
//
// Owns: one value type for the five surfaces (the fields a type uses are listed at each type),
// the signed geometric distance of a point to a surface and the surface normal at the point's
// foot, and the surface type names. Frames: whatever frame the caller's points are in (the CLI
// uses the scanner frame).
// Thread-safety: value type and pure functions.
#pragma once

#include <array>
#include <string_view>

#include "storage/status.hpp"

namespace asbuilt {

using Vec3 = std::array<double, 3>;

enum class PrimitiveType { kPlane = 0, kCylinder = 1, kCone = 2, kSphere = 3, kTorus = 4 };
inline constexpr int kPrimitiveTypes = 5;

std::string_view PrimitiveTypeName(PrimitiveType type);  // "plane", "cylinder", ...
// kInvalidArgument naming the accepted names.
Result<PrimitiveType> ParsePrimitiveType(std::string_view name);

struct Primitive {
  PrimitiveType type = PrimitiveType::kPlane;
  // plane: n·p + offset = 0, |n| = 1, n towards the side the points were seen from.
  Vec3 normal{0, 0, 1};
  double offset = 0;
  // cylinder, cone: a point on the axis and the unit axis direction; the cylinder's radius; the
  // cone's radius at axis_point and half-angle (radians, > 0), the radius growing along axis_dir:
  // r(h) = radius + h·tan(half_angle) at signed height h from axis_point.
  Vec3 axis_point{0, 0, 0};
  Vec3 axis_dir{0, 0, 1};
  double radius = 0;
  double half_angle = 0;
  // sphere: centre and radius; torus: centre, axis_dir, major_radius (centre to tube axis) and
  // minor_radius (the tube's).
  Vec3 center{0, 0, 0};
  double major_radius = 0, minor_radius = 0;
};

// Signed distance from p to the surface: positive on the side of the normal for planes, outside
// for the others. Exact for plane, cylinder, sphere and torus; for a cone the distance to the
// cone's nearest generator line, exact away from the apex.
double SignedDistance(const Primitive& primitive, const Vec3& p);

// The unit outward surface normal at the foot of p (for a plane, `normal`). Zero where it is
// undefined (p on a cylinder's axis, at a sphere's centre, on a torus's tube axis).
Vec3 SurfaceNormal(const Primitive& primitive, const Vec3& p);

}  // namespace asbuilt
