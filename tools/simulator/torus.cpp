#include "tools/simulator/torus.hpp"

#include <algorithm>
#include <cmath>

namespace asbuilt::sim {
namespace {

double Evaluate(const double* c, int degree, double x) {
  double value = c[degree];
  for (int i = degree - 1; i >= 0; --i)
    value = value * x + c[i];
  return value;
}

// Safeguarded Newton on [a, b] where f(a) and f(b) have opposite signs (Numerical Recipes'
// rtsafe): a Newton step is taken when it stays inside the bracket, bisection otherwise.
double RefineRoot(const double* c, int degree, double a, double b, double fa) {
  double neg = fa < 0 ? a : b;
  double pos = fa < 0 ? b : a;
  double x = 0.5 * (a + b);
  for (int iteration = 0; iteration < 100; ++iteration) {
    double f = c[degree], df = 0;
    for (int i = degree - 1; i >= 0; --i) {
      df = df * x + f;
      f = f * x + c[i];
    }
    if (f == 0) return x;
    (f < 0 ? neg : pos) = x;
    const double low = std::min(neg, pos), high = std::max(neg, pos);
    double next = df != 0 ? x - f / df : 0.5 * (low + high);
    if (!(next > low && next < high)) next = 0.5 * (low + high);
    if (std::abs(next - x) <= 1e-15 * (1.0 + std::abs(x)) ||
        high - low <= 1e-15 * (1.0 + std::abs(x)))
      return next;
    x = next;
  }
  return x;
}

}  // namespace

int PolynomialRootsInInterval(const double* coeffs, int degree, double lo, double hi,
                              double* roots) {
  if (degree <= 2) {
    double r[2];
    const int n = degree == 2 ? SolveQuadratic(coeffs[2], coeffs[1], coeffs[0], r)
                              : SolveQuadratic(0.0, coeffs[1], coeffs[0], r);
    int count = 0;
    for (int i = 0; i < n; ++i)
      if (r[i] >= lo && r[i] <= hi) roots[count++] = r[i];
    return count;
  }
  // The critical points (roots of the derivative) cut [lo, hi] into monotone pieces.
  double derivative[4];
  for (int i = 1; i <= degree; ++i)
    derivative[i - 1] = i * coeffs[i];
  double breaks[6];
  breaks[0] = lo;
  const int critical = PolynomialRootsInInterval(derivative, degree - 1, lo, hi, breaks + 1);
  breaks[critical + 1] = hi;
  int count = 0;
  auto add = [&](double x) {
    if (count == 0 || roots[count - 1] != x) roots[count++] = x;
  };
  double fa = Evaluate(coeffs, degree, breaks[0]);
  for (int k = 0; k <= critical; ++k) {
    const double a = breaks[k], b = breaks[k + 1];
    const double fb = Evaluate(coeffs, degree, b);
    if (fa == 0) {
      add(a);
    } else if (fb != 0 && (fa < 0) != (fb < 0)) {
      add(RefineRoot(coeffs, degree, a, b, fa));
    }
    fa = fb;
  }
  if (fa == 0) add(breaks[critical + 1]);
  return count;
}

Status TorusShape::Prepare() {
  if (!(minor_radius > 0)) return Status::BadInput("minor_radius must be positive");
  if (!(major_radius > minor_radius))
    return Status::BadInput("major_radius must exceed minor_radius (a ring torus)");
  if (!(sweep > 0 && sweep <= 2 * kPi + 1e-12))
    return Status::BadInput("sweep must lie in (0°, 360°]");
  if (!(axis.norm() > 1e-12)) return Status::BadInput("axis must be a non-zero vector");
  const Vec3 e3 = axis.normalized();
  // A start direction slightly off the bend plane (rounded input) is projected onto it.
  const Vec3 in_plane = start_direction - start_direction.dot(e3) * e3;
  if (!(in_plane.norm() > 1e-6 * start_direction.norm()))
    return Status::BadInput("start_direction must not be parallel to axis");
  const Vec3 e1 = in_plane.normalized();
  frame.col(0) = e1;
  frame.col(1) = e3.cross(e1);
  frame.col(2) = e3;
  return Status::Ok();
}

bool TorusShape::Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const {
  // Local frame scaled so that the major radius is 1; t scales by the same factor.
  const double scale = 1.0 / major_radius;
  const Vec3 o = frame.transpose() * (ray.origin - center) * scale;
  const Vec3 d = frame.transpose() * ray.direction;
  const double a = minor_radius * scale;
  double lo = tmin * scale, hi = tmax * scale;
  // Clip to the slab |z| ≤ a and the bounding sphere |p| ≤ 1 + a.
  if (d.z() != 0) {
    double t0 = (-a - o.z()) / d.z(), t1 = (a - o.z()) / d.z();
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  } else if (std::abs(o.z()) > a) {
    return false;
  }
  const double b = o.dot(d);
  const double disc = (1 + a) * (1 + a) - (o - b * d).squaredNorm();
  if (disc < 0) return false;
  const double root = std::sqrt(disc);
  lo = std::max(lo, -b - root);
  hi = std::min(hi, -b + root);
  if (!(lo < hi)) return false;
  // (|p|² + 1 - a²)² = 4 (px² + py²) with p = q + u d, q the clipped entry point, u ∈ [0, hi-lo].
  const Vec3 q = o + lo * d;
  const double f = q.dot(d);
  const double e = q.squaredNorm() + 1 - a * a;
  const double dxy = d.x() * d.x() + d.y() * d.y();
  const double qdxy = q.x() * d.x() + q.y() * d.y();
  const double qxy = q.x() * q.x() + q.y() * q.y();
  const double coeffs[5] = {e * e - 4 * qxy, 4 * e * f - 8 * qdxy, 4 * f * f + 2 * e - 4 * dxy,
                            4 * f, 1.0};
  double roots[4];
  const int n = PolynomialRootsInInterval(coeffs, 4, 0.0, hi - lo, roots);
  const bool full = sweep >= 2 * kPi;
  for (int i = 0; i < n; ++i) {
    const double t = (lo + roots[i]) * major_radius;
    if (!(t > tmin && t < tmax)) continue;
    const Vec3 p = q + roots[i] * d;
    if (!full) {
      double angle = std::atan2(p.y(), p.x());
      if (angle < 0) angle += 2 * kPi;
      if (angle > sweep) continue;
    }
    const double rxy = std::hypot(p.x(), p.y());
    const Vec3 ring = rxy > 0 ? Vec3(p.x() / rxy, p.y() / rxy, 0) : Vec3::UnitX();
    hit.t = t;
    hit.normal = frame * (p - ring).normalized();
    return true;
  }
  return false;
}

Aabb TorusShape::Bounds() const {
  // Bounds of the centre arc (its ends and the per-axis extremes that fall inside the sweep),
  // grown by the tube radius: exact for a tube swept along a curve.
  const Vec3 e1 = frame.col(0), e2 = frame.col(1);
  Aabb box;
  auto add_angle = [&](double angle) {
    box.Extend(center + major_radius * (std::cos(angle) * e1 + std::sin(angle) * e2));
  };
  add_angle(0);
  add_angle(std::min(sweep, 2 * kPi));
  for (int k = 0; k < 3; ++k) {
    double extreme = std::atan2(e2[k], e1[k]);
    for (int side = 0; side < 2; ++side, extreme += kPi) {
      double angle = std::fmod(extreme, 2 * kPi);
      if (angle < 0) angle += 2 * kPi;
      if (angle <= sweep) add_angle(angle);
    }
  }
  return box.Padded(minor_radius);
}

}  // namespace asbuilt::sim
