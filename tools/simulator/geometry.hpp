// Simulator geometry: rays, axis-aligned boxes and the quadric/planar primitives of a scene
// (infinite plane, rectangle, planar polygon, oriented box, sphere, finite cylinder, cone frustum)
// with exact analytic ray intersections. The torus segment and the height field live in their own
// files (torus.hpp, heightfield.hpp) because their intersection needs iterative machinery.
//
// Owns: the shape parameter structs, their validation (Prepare) and Intersect/Bounds.
// Thread-safety: a shape is immutable once Prepare() succeeded; Intersect() and Bounds() are const
// and may be called from any number of threads at once.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products, rotations
#include <limits>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt::sim {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

struct Ray {
  Vec3 origin;
  Vec3 direction;  // unit length
};

// The nearest intersection found: distance along the (unit) ray and the unit surface normal.
// The normal's side is not defined (it may face away from the ray); callers use |cos|.
struct Hit {
  double t = kInfinity;
  Vec3 normal = Vec3::UnitZ();
};

struct Aabb {
  Vec3 min = Vec3::Constant(kInfinity);
  Vec3 max = Vec3::Constant(-kInfinity);

  void Extend(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  void Extend(const Aabb& b) {
    min = min.cwiseMin(b.min);
    max = max.cwiseMax(b.max);
  }
  bool Empty() const { return !(min.array() <= max.array()).all(); }
  Vec3 Center() const { return 0.5 * (min + max); }
  double SurfaceArea() const {
    const Vec3 e = (max - min).cwiseMax(0.0);
    return 2.0 * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
  }
  // Grown by `pad` in every direction (bounds are kept conservative against rounding).
  Aabb Padded(double pad) const {
    return {(min.array() - pad).matrix(), (max.array() + pad).matrix()};
  }
};

// Real roots of a t² + b t + c = 0 in ascending order, by the cancellation-free form
// q = -(b + sign(b)·√disc)/2. Returns the number of roots (0, 1 or 2); a = 0 degrades to linear.
int SolveQuadratic(double a, double b, double c, double roots[2]);

// Rotation by `angle` radians about `axis` (any non-zero length).
Mat3 AxisAngleRotation(const Vec3& axis, double angle);

// A unit vector perpendicular to unit `n`.
Vec3 AnyPerpendicular(const Vec3& n);

// Infinite plane through `point` with normal `normal` (any length). Unbounded: the ray caster
// tests it outside the BVH. Prepare() leaves the parameters as given (so that they write back
// unchanged into the truth JSON) and derives the unit normal.
struct PlaneShape {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();
  Vec3 unit_normal = Vec3::UnitZ();  // derived

  Status Prepare();
  bool Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const;
};

// Parallelogram corner + a·u + b·v, 0 ≤ a, b ≤ 1 (a rectangle when u ⟂ v).
struct RectangleShape {
  Vec3 corner = Vec3::Zero();
  Vec3 u = Vec3::UnitX();
  Vec3 v = Vec3::UnitY();
  // Derived by Prepare().
  Vec3 normal = Vec3::UnitZ();
  Vec3 dual_u = Vec3::UnitX();  // a = (p - corner)·dual_u
  Vec3 dual_v = Vec3::UnitY();  // b = (p - corner)·dual_v

  Status Prepare();
  bool Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const;
  Aabb Bounds() const;
};

// Simple planar polygon (convex or not; even-odd rule), vertices in order.
struct PolygonShape {
  std::vector<Vec3> vertices;
  // Derived by Prepare().
  Vec3 normal = Vec3::UnitZ();
  Vec3 axis_a = Vec3::UnitX();
  Vec3 axis_b = Vec3::UnitY();
  std::vector<Vec2> local;  // vertices in the (axis_a, axis_b) frame about vertices[0]

  Status Prepare();
  bool Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const;
  Aabb Bounds() const;
};

// Oriented box: `center`, full edge lengths `size` along the columns of `rotation`.
struct BoxShape {
  Vec3 center = Vec3::Zero();
  Vec3 size = Vec3::Ones();
  Mat3 rotation = Mat3::Identity();  // world ← box; columns are the box axes
  // Derived by Prepare().
  Vec3 half = Vec3::Constant(0.5);

  Status Prepare();
  bool Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const;
  Aabb Bounds() const;
};

struct SphereShape {
  Vec3 center = Vec3::Zero();
  double radius = 1.0;

  Status Prepare();
  bool Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const;
  Aabb Bounds() const;
};

// Finite right circular cylinder on the segment start→end. Without caps it is a tube open at
// both ends (a pipe: the inside is visible through the opening); with caps a closed solid
// (a flange, a tank).
struct CylinderShape {
  Vec3 start = Vec3::Zero();
  Vec3 end = Vec3::UnitZ();
  double radius = 1.0;
  bool caps = false;
  // Derived by Prepare().
  Vec3 axis = Vec3::UnitZ();
  double length = 1.0;

  Status Prepare();
  bool Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const;
  Aabb Bounds() const;
};

// Cone frustum (a reducer): radius start_radius at start, end_radius at end, linear between;
// one radius may be 0 (a full cone). Optional end caps as for the cylinder.
struct ConeShape {
  Vec3 start = Vec3::Zero();
  Vec3 end = Vec3::UnitZ();
  double start_radius = 1.0;
  double end_radius = 0.5;
  bool caps = false;
  // Derived by Prepare().
  Vec3 axis = Vec3::UnitZ();
  double length = 1.0;
  double slope = -0.5;  // d(radius)/d(axial distance)

  Status Prepare();
  bool Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const;
  Aabb Bounds() const;
};

// Hit of the ray with a disk (center, unit normal, radius) in (tmin, tmax), if nearer than hit.t.
bool IntersectDisk(const Ray& ray, const Vec3& center, const Vec3& normal, double radius,
                   double tmin, double tmax, Hit& hit);

// Bounds of a disk (center, unit normal, radius): exact per axis, r·sqrt(1 - n_k²).
Aabb DiskBounds(const Vec3& center, const Vec3& normal, double radius);

}  // namespace asbuilt::sim
