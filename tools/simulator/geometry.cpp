#include "tools/simulator/geometry.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace asbuilt::sim {
namespace {

std::string Str(double v) {
  return std::to_string(v);
}

// Ascending roots of a t² + 2 h t + c = 0 given disc = h² - a c ≥ 0 (the "half-b" form keeps the
// quadratics of the cylinder and cone free of the factor 2 and of cancellation).
int HalfQuadraticRoots(double a, double h, double c, double disc, double roots[2]) {
  if (disc < 0) return 0;
  const double q = -(h + std::copysign(std::sqrt(disc), h));
  if (q == 0) {
    roots[0] = 0;  // h = 0 and disc = 0: a double root at 0 (c = 0)
    return 1;
  }
  double t0 = q / a;
  double t1 = c / q;
  if (t0 > t1) std::swap(t0, t1);
  roots[0] = t0;
  roots[1] = t1;
  return 2;
}

}  // namespace

int SolveQuadratic(double a, double b, double c, double roots[2]) {
  if (a == 0) {
    if (b == 0) return 0;
    roots[0] = -c / b;
    return 1;
  }
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return 0;
  const double q = -0.5 * (b + std::copysign(std::sqrt(disc), b));
  if (q == 0) {
    roots[0] = 0;
    return 1;
  }
  double t0 = q / a;
  double t1 = c / q;
  if (t0 > t1) std::swap(t0, t1);
  roots[0] = t0;
  roots[1] = t1;
  return 2;
}

Mat3 AxisAngleRotation(const Vec3& axis, double angle) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

Vec3 AnyPerpendicular(const Vec3& n) {
  // Cross with the world axis least aligned with n: never degenerate.
  const Vec3 helper = std::abs(n.x()) < 0.6   ? Vec3::UnitX()
                      : std::abs(n.y()) < 0.6 ? Vec3::UnitY()
                                              : Vec3::UnitZ();
  return n.cross(helper).normalized();
}

// ---- plane ----------------------------------------------------------------------------------

Status PlaneShape::Prepare() {
  if (!(normal.norm() > 1e-12)) return Status::BadInput("normal must be a non-zero vector");
  unit_normal = normal.normalized();
  return Status::Ok();
}

bool PlaneShape::Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const {
  const double denom = ray.direction.dot(unit_normal);
  if (denom == 0) return false;
  const double t = (point - ray.origin).dot(unit_normal) / denom;
  if (!(t > tmin && t < tmax)) return false;
  hit.t = t;
  hit.normal = unit_normal;
  return true;
}

// ---- rectangle ------------------------------------------------------------------------------

Status RectangleShape::Prepare() {
  const Vec3 n = u.cross(v);
  if (!(n.norm() > 1e-12 * std::max(1.0, u.norm() * v.norm())))
    return Status::BadInput("edge vectors u and v must be non-zero and not parallel");
  normal = n.normalized();
  // Dual basis: (p - corner)·dual_u = a for p = corner + a u + b v, also for a parallelogram.
  const double uu = u.dot(u), uv = u.dot(v), vv = v.dot(v);
  const double det = uu * vv - uv * uv;
  dual_u = (vv * u - uv * v) / det;
  dual_v = (uu * v - uv * u) / det;
  return Status::Ok();
}

bool RectangleShape::Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const {
  const double denom = ray.direction.dot(normal);
  if (denom == 0) return false;
  const double t = (corner - ray.origin).dot(normal) / denom;
  if (!(t > tmin && t < tmax)) return false;
  const Vec3 q = ray.origin + t * ray.direction - corner;
  const double a = q.dot(dual_u), b = q.dot(dual_v);
  if (a < 0 || a > 1 || b < 0 || b > 1) return false;
  hit.t = t;
  hit.normal = normal;
  return true;
}

Aabb RectangleShape::Bounds() const {
  Aabb box;
  box.Extend(corner);
  box.Extend(corner + u);
  box.Extend(corner + v);
  box.Extend(corner + u + v);
  return box;
}

// ---- polygon --------------------------------------------------------------------------------

Status PolygonShape::Prepare() {
  if (vertices.size() < 3) return Status::BadInput("a polygon needs at least 3 vertices");
  // Newell's method: a robust normal for any simple polygon, also a non-convex one.
  Vec3 n = Vec3::Zero();
  Aabb box;
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Vec3& a = vertices[i];
    const Vec3& b = vertices[(i + 1) % vertices.size()];
    n += Vec3((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
              (a.x() - b.x()) * (a.y() + b.y()));
    box.Extend(a);
  }
  const double extent = (box.max - box.min).norm();
  if (!(n.norm() > 1e-12 * std::max(1.0, extent * extent)))
    return Status::BadInput("polygon has zero area (collinear vertices)");
  normal = n.normalized();
  double off_plane = 0;
  for (const Vec3& p : vertices)
    off_plane = std::max(off_plane, std::abs((p - vertices[0]).dot(normal)));
  if (off_plane > 1e-6 * std::max(1.0, extent))
    return Status::BadInput("polygon vertices are not coplanar (a vertex is " + Str(off_plane) +
                            " m off the plane)");
  axis_a = AnyPerpendicular(normal);
  axis_b = normal.cross(axis_a);
  local.clear();
  for (const Vec3& p : vertices) {
    const Vec3 q = p - vertices[0];
    local.emplace_back(q.dot(axis_a), q.dot(axis_b));
  }
  return Status::Ok();
}

bool PolygonShape::Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const {
  const double denom = ray.direction.dot(normal);
  if (denom == 0) return false;
  const double t = (vertices[0] - ray.origin).dot(normal) / denom;
  if (!(t > tmin && t < tmax)) return false;
  const Vec3 q = ray.origin + t * ray.direction - vertices[0];
  const double x = q.dot(axis_a), y = q.dot(axis_b);
  // Crossing number (even-odd rule) with the half-open edge convention.
  bool inside = false;
  for (std::size_t i = 0, j = local.size() - 1; i < local.size(); j = i++) {
    const Vec2& a = local[i];
    const Vec2& b = local[j];
    if ((a.y() > y) != (b.y() > y)) {
      const double cross_x = a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
      if (x < cross_x) inside = !inside;
    }
  }
  if (!inside) return false;
  hit.t = t;
  hit.normal = normal;
  return true;
}

Aabb PolygonShape::Bounds() const {
  Aabb box;
  for (const Vec3& p : vertices)
    box.Extend(p);
  return box;
}

// ---- box ------------------------------------------------------------------------------------

Status BoxShape::Prepare() {
  if (!(size.minCoeff() > 0)) return Status::BadInput("box size must be positive in x, y and z");
  if (!((rotation.transpose() * rotation - Mat3::Identity()).norm() < 1e-9))
    return Status::BadInput("box rotation is not orthonormal");
  half = 0.5 * size;
  return Status::Ok();
}

bool BoxShape::Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const {
  const Vec3 o = rotation.transpose() * (ray.origin - center);
  const Vec3 d = rotation.transpose() * ray.direction;
  double t_near = -kInfinity, t_far = kInfinity;
  int axis_near = 0, axis_far = 0;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0) {
      if (std::abs(o[k]) > half[k]) return false;
      continue;
    }
    const double inv = 1.0 / d[k];
    double t0 = (-half[k] - o[k]) * inv;
    double t1 = (half[k] - o[k]) * inv;
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_near) {
      t_near = t0;
      axis_near = k;
    }
    if (t1 < t_far) {
      t_far = t1;
      axis_far = k;
    }
  }
  if (t_near > t_far) return false;
  if (t_near > tmin && t_near < tmax) {
    hit.t = t_near;
    hit.normal = rotation.col(axis_near) * (d[axis_near] > 0 ? -1.0 : 1.0);
    return true;
  }
  // The ray starts inside: it meets the box from within, at the exit face.
  if (t_near <= tmin && t_far > tmin && t_far < tmax) {
    hit.t = t_far;
    hit.normal = rotation.col(axis_far) * (d[axis_far] > 0 ? 1.0 : -1.0);
    return true;
  }
  return false;
}

Aabb BoxShape::Bounds() const {
  const Vec3 extent = rotation.cwiseAbs() * half;
  return {center - extent, center + extent};
}

// ---- sphere ---------------------------------------------------------------------------------

Status SphereShape::Prepare() {
  if (!(radius > 0)) return Status::BadInput("radius must be positive");
  return Status::Ok();
}

bool SphereShape::Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const {
  // Discriminant from the perpendicular offset (Haines et al., Ray Tracing Gems ch. 7): no
  // cancellation when the sphere is small and far away.
  const Vec3 f = ray.origin - center;
  const double b = f.dot(ray.direction);
  const Vec3 l = f - b * ray.direction;
  const double disc = radius * radius - l.squaredNorm();
  if (disc < 0) return false;
  const double c = f.squaredNorm() - radius * radius;
  double roots[2];
  const int n = HalfQuadraticRoots(1.0, b, c, disc, roots);
  for (int i = 0; i < n; ++i) {
    if (roots[i] > tmin && roots[i] < tmax) {
      hit.t = roots[i];
      hit.normal = (f + roots[i] * ray.direction).normalized();
      return true;
    }
  }
  return false;
}

Aabb SphereShape::Bounds() const {
  return {center - Vec3::Constant(radius), center + Vec3::Constant(radius)};
}

// ---- disks (caps) ---------------------------------------------------------------------------

bool IntersectDisk(const Ray& ray, const Vec3& center, const Vec3& normal, double radius,
                   double tmin, double tmax, Hit& hit) {
  const double denom = ray.direction.dot(normal);
  if (denom == 0) return false;
  const double t = (center - ray.origin).dot(normal) / denom;
  if (!(t > tmin && t < tmax && t < hit.t)) return false;
  if ((ray.origin + t * ray.direction - center).squaredNorm() > radius * radius) return false;
  hit.t = t;
  hit.normal = normal;
  return true;
}

Aabb DiskBounds(const Vec3& center, const Vec3& normal, double radius) {
  const Vec3 extent = radius * (Vec3::Ones() - normal.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  return {center - extent, center + extent};
}

// ---- cylinder -------------------------------------------------------------------------------

Status CylinderShape::Prepare() {
  if (!(radius > 0)) return Status::BadInput("radius must be positive");
  length = (end - start).norm();
  if (!(length > 0)) return Status::BadInput("start and end must differ");
  axis = (end - start) / length;
  return Status::Ok();
}

bool CylinderShape::Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const {
  const Vec3 w = ray.origin - start;
  const double ws = w.dot(axis), ds = ray.direction.dot(axis);
  const Vec3 wp = w - ws * axis;
  const Vec3 dp = ray.direction - ds * axis;
  const double a = dp.squaredNorm();
  Hit best;
  best.t = tmax;
  bool found = false;
  if (a > 1e-18) {
    // b² - a c rewritten as a r² - |wp × dp|²: exact cancellation-free discriminant.
    const double h = wp.dot(dp);
    const double disc = a * radius * radius - wp.cross(dp).squaredNorm();
    double roots[2];
    const int n = HalfQuadraticRoots(a, h, wp.squaredNorm() - radius * radius, disc, roots);
    for (int i = 0; i < n; ++i) {
      const double t = roots[i];
      if (!(t > tmin && t < best.t)) continue;
      const double s = ws + t * ds;
      if (s < 0 || s > length) continue;
      best.t = t;
      best.normal = (wp + t * dp).normalized();
      found = true;
      break;
    }
  }
  if (caps) {
    found |= IntersectDisk(ray, start, axis, radius, tmin, tmax, best);
    found |= IntersectDisk(ray, end, axis, radius, tmin, tmax, best);
  }
  if (found) hit = best;
  return found;
}

Aabb CylinderShape::Bounds() const {
  Aabb box = DiskBounds(start, axis, radius);
  box.Extend(DiskBounds(end, axis, radius));
  return box;
}

// ---- cone -----------------------------------------------------------------------------------

Status ConeShape::Prepare() {
  if (!(start_radius >= 0 && end_radius >= 0 && start_radius + end_radius > 0))
    return Status::BadInput("radii must be non-negative and not both zero");
  length = (end - start).norm();
  if (!(length > 0)) return Status::BadInput("start and end must differ");
  axis = (end - start) / length;
  slope = (end_radius - start_radius) / length;
  return Status::Ok();
}

bool ConeShape::Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const {
  // |w⊥ + t d⊥|² = (r0 + k (ws + t ds))², a quadratic a t² + 2 h t + c = 0.
  const Vec3 w = ray.origin - start;
  const double ws = w.dot(axis), ds = ray.direction.dot(axis);
  const Vec3 wp = w - ws * axis;
  const Vec3 dp = ray.direction - ds * axis;
  const double m = start_radius + slope * ws;
  const double a = dp.squaredNorm() - slope * slope * ds * ds;
  const double h = wp.dot(dp) - slope * ds * m;
  const double c = wp.squaredNorm() - m * m;
  double roots[2];
  int n = 0;
  if (std::abs(a) < 1e-14) {
    // The ray is parallel to a generator line: one crossing.
    if (h != 0) roots[n++] = -c / (2 * h);
  } else {
    n = HalfQuadraticRoots(a, h, c, h * h - a * c, roots);
  }
  Hit best;
  best.t = tmax;
  bool found = false;
  for (int i = 0; i < n; ++i) {
    const double t = roots[i];
    if (!(t > tmin && t < best.t)) continue;
    const double s = ws + t * ds;
    if (s < 0 || s > length) continue;
    const Vec3 radial = wp + t * dp;
    const double rn = radial.norm();
    const Vec3 er = rn > 0 ? Vec3(radial / rn) : AnyPerpendicular(axis);
    best.t = t;
    best.normal = (er - slope * axis).normalized();
    found = true;
    break;
  }
  if (caps) {
    if (start_radius > 0) found |= IntersectDisk(ray, start, axis, start_radius, tmin, tmax, best);
    if (end_radius > 0) found |= IntersectDisk(ray, end, axis, end_radius, tmin, tmax, best);
  }
  if (found) hit = best;
  return found;
}

Aabb ConeShape::Bounds() const {
  Aabb box = DiskBounds(start, axis, start_radius);
  box.Extend(DiskBounds(end, axis, end_radius));
  return box;
}

}  // namespace asbuilt::sim
