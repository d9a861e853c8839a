// Convex prism solid: a convex planar polygon swept along a straight `extrude` vector (a wedge, a
// ramp, a notch). Its faces are half-spaces, so a ray meets it in one interval — the property the
// subtractive (CSG) objects of csg.hpp rely on — and its volume is exact: area × height.
//
// Owns: PrismShape — validation (planar, convex, not flat), exact ray intersection (Kay–Kajiya
// style clipping of the ray against the face planes), bounds, the ray's interval, the point
// membership test and the analytic volume.
// Thread-safety: immutable after Prepare(); every const member may run on any number of threads.
#pragma once

#include <vector>

#include "storage/status.hpp"
#include "tools/simulator/geometry.hpp"

namespace asbuilt::sim {

// The stretch of a ray inside a convex solid, with the outward unit normals where it enters
// (t0) and leaves (t1). t0 may be negative when the ray starts inside.
struct RayInterval {
  double t0 = 0, t1 = 0;
  Vec3 normal0 = Vec3::UnitZ(), normal1 = Vec3::UnitZ();
};

struct PrismShape {
  std::vector<Vec3> vertices;  // the base polygon, convex, in order (either winding)
  Vec3 extrude = Vec3::UnitZ();
  // Derived by Prepare(): outward unit normals n_k and offsets d_k, the solid is n_k·x ≤ d_k.
  std::vector<Vec3> normals;
  std::vector<double> offsets;
  double base_area = 0;

  Status Prepare();
  bool Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const;
  Aabb Bounds() const;
  // False when the ray's line misses the solid.
  bool Interval(const Ray& ray, RayInterval& out) const;
  bool Contains(const Vec3& p) const;
  double Volume() const;
};

}  // namespace asbuilt::sim
