#include "algorithms/primitive.hpp"

#include <cmath>
#include <string>

#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

using vec3::Dot;
using vec3::Norm;
using vec3::Scale;
using vec3::Sub;
Vec3 Unit(const Vec3& a) {
  const double n = Norm(a);
  return n > 0 ? Scale(a, 1 / n) : Vec3{0, 0, 0};
}

constexpr std::string_view kNames[kPrimitiveTypes] = {"plane", "cylinder", "cone", "sphere",
                                                      "torus"};

}  // namespace

std::string_view PrimitiveTypeName(PrimitiveType type) {
  return kNames[static_cast<int>(type)];
}

Result<PrimitiveType> ParsePrimitiveType(std::string_view name) {
  for (int i = 0; i < kPrimitiveTypes; ++i)
    if (kNames[i] == name) return static_cast<PrimitiveType>(i);
  return Status::InvalidArgument("unknown surface type '" + std::string(name) +
                                 "' (plane, cylinder, cone, sphere, torus)");
}

double SignedDistance(const Primitive& s, const Vec3& p) {
  switch (s.type) {
    case PrimitiveType::kPlane:
      return Dot(s.normal, p) + s.offset;
    case PrimitiveType::kCylinder: {
      const Vec3 w = Sub(p, s.axis_point);
      const Vec3 d = Sub(w, Scale(s.axis_dir, Dot(w, s.axis_dir)));
      return Norm(d) - s.radius;
    }
    case PrimitiveType::kCone: {
      const Vec3 w = Sub(p, s.axis_point);
      const double h = Dot(w, s.axis_dir);
      const double rho = Norm(Sub(w, Scale(s.axis_dir, h)));
      return rho * std::cos(s.half_angle) - s.radius * std::cos(s.half_angle) -
             h * std::sin(s.half_angle);
    }
    case PrimitiveType::kSphere:
      return Norm(Sub(p, s.center)) - s.radius;
    case PrimitiveType::kTorus: {
      const Vec3 w = Sub(p, s.center);
      const double h = Dot(w, s.axis_dir);
      const double rho = Norm(Sub(w, Scale(s.axis_dir, h)));
      return std::hypot(rho - s.major_radius, h) - s.minor_radius;
    }
  }
  return 0;
}

Vec3 SurfaceNormal(const Primitive& s, const Vec3& p) {
  switch (s.type) {
    case PrimitiveType::kPlane:
      return s.normal;
    case PrimitiveType::kCylinder: {
      const Vec3 w = Sub(p, s.axis_point);
      return Unit(Sub(w, Scale(s.axis_dir, Dot(w, s.axis_dir))));
    }
    case PrimitiveType::kCone: {
      const Vec3 w = Sub(p, s.axis_point);
      const Vec3 radial = Unit(Sub(w, Scale(s.axis_dir, Dot(w, s.axis_dir))));
      const double c = std::cos(s.half_angle), sn = std::sin(s.half_angle);
      return Unit(Sub(Scale(radial, c), Scale(s.axis_dir, sn)));
    }
    case PrimitiveType::kSphere:
      return Unit(Sub(p, s.center));
    case PrimitiveType::kTorus: {
      const Vec3 w = Sub(p, s.center);
      const double h = Dot(w, s.axis_dir);
      const Vec3 radial = Unit(Sub(w, Scale(s.axis_dir, h)));
      const Vec3 spine = Scale(radial, s.major_radius);  // nearest point of the tube's axis
      return Unit(Sub(w, spine));
    }
  }
  return {0, 0, 0};
}

}  // namespace asbuilt
