// Torus segment (a pipe elbow; with a 180° sweep an arch rib) and the polynomial root finder its
// ray intersection needs.
//
// Owns: TorusShape (validation, exact intersection, tight bounds) and PolynomialRootsInInterval.
// The quartic is solved by root isolation rather than Ferrari's closed form, which loses roots
// when the ray grazes the tube: the roots of the derivative split the search interval into
// monotone pieces, each holding at most one root, refined by safeguarded Newton–bisection. The
// ray is first scaled by 1/R and moved to where it enters the torus' bounding sphere, so the
// quartic is well conditioned whatever the range; the roots are converged to 1e-13·R (far below
// the 0.1 mm output resolution for any plausible bend radius).
// Thread-safety: immutable after Prepare(); Intersect()/Bounds() const, callable concurrently.
#pragma once

#include "tools/simulator/geometry.hpp"

namespace asbuilt::sim {

// Real roots of sum_i coeffs[i]·x^i (1 ≤ degree ≤ 4, coeffs[degree] ≠ 0) inside [lo, hi], in
// ascending order, into `roots` (room for `degree` values). Simple roots are found exactly to
// the tolerance; a double root (tangency) is reported only where the polynomial is exactly 0.
int PolynomialRootsInInterval(const double* coeffs, int degree, double lo, double hi,
                              double* roots);

// Part of a torus: the tube of radius `minor_radius` around the circular arc of radius
// `major_radius` about `center` in the plane perpendicular to `axis`. The arc starts at
// center + major_radius·start_direction and sweeps `sweep` radians counter-clockwise about `axis`
// (right-hand rule). The ends are open, as for a pipe.
struct TorusShape {
  Vec3 center = Vec3::Zero();
  Vec3 axis = Vec3::UnitZ();
  Vec3 start_direction = Vec3::UnitX();
  double major_radius = 1.0;
  double minor_radius = 0.1;
  double sweep = kPi / 2;  // radians, (0, 2π]
  // Derived by Prepare(): columns e1 = start direction, e2 = axis × e1, e3 = axis.
  Mat3 frame = Mat3::Identity();

  Status Prepare();
  bool Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const;
  Aabb Bounds() const;
};

}  // namespace asbuilt::sim
