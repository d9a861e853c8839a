#include "tools/simulator/prism.hpp"

#include <cmath>

namespace asbuilt::sim {

Status PrismShape::Prepare() {
  const std::size_t n = vertices.size();
  if (n < 3) return Status::BadInput("a prism needs at least 3 base vertices");
  Vec3 centroid = Vec3::Zero();
  for (const Vec3& v : vertices)
    centroid += v;
  centroid /= static_cast<double>(n);
  // Newell's normal: robust for any planar polygon, its length is twice the area.
  Vec3 newell = Vec3::Zero();
  double size = 0;
  for (std::size_t i = 0; i < n; ++i) {
    newell += vertices[i].cross(vertices[(i + 1) % n]);
    size = std::max(size, (vertices[i] - centroid).norm());
  }
  base_area = 0.5 * newell.norm();
  if (!(base_area > 1e-12 * size * size) || !(size > 0))
    return Status::BadInput("the prism's base polygon has no area");
  const Vec3 plane = newell.normalized();
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs((vertices[i] - centroid).dot(plane)) > 1e-6 * size)
      return Status::BadInput("the prism's base vertex " + std::to_string(i) +
                              " is off the plane of the others");
  }
  const double height = extrude.dot(plane);
  if (!(std::abs(height) > 1e-9 * std::max(1.0, size)))
    return Status::BadInput("the prism's extrude vector lies in its base plane");
  normals.clear();
  offsets.clear();
  const Vec3 inner = centroid + 0.5 * extrude;
  auto add = [&](Vec3 normal, const Vec3& through) {
    normal.normalize();
    if (normal.dot(inner - through) > 0) normal = -normal;
    normals.push_back(normal);
    offsets.push_back(normal.dot(through));
  };
  for (std::size_t i = 0; i < n; ++i)
    add((vertices[(i + 1) % n] - vertices[i]).cross(extrude), vertices[i]);
  add(plane, vertices[0]);
  add(plane, vertices[0] + extrude);
  // Convex: every base vertex on the inner side of every side face.
  for (std::size_t k = 0; k < n; ++k) {
    for (std::size_t i = 0; i < n; ++i) {
      if (normals[k].dot(vertices[i]) - offsets[k] > 1e-9 * size)
        return Status::BadInput("the prism's base polygon is not convex (at vertex " +
                                std::to_string(i) + ")");
    }
  }
  return Status::Ok();
}

bool PrismShape::Interval(const Ray& ray, RayInterval& out) const {
  out.t0 = -kInfinity;
  out.t1 = kInfinity;
  for (std::size_t k = 0; k < normals.size(); ++k) {
    const double along = normals[k].dot(ray.direction);
    const double gap = offsets[k] - normals[k].dot(ray.origin);  // ≥ 0: origin on the inner side
    if (along == 0) {
      if (gap < 0) return false;
      continue;
    }
    const double t = gap / along;
    if (along < 0) {
      if (t > out.t0) {
        out.t0 = t;
        out.normal0 = normals[k];
      }
    } else if (t < out.t1) {
      out.t1 = t;
      out.normal1 = normals[k];
    }
  }
  return out.t0 <= out.t1;
}

bool PrismShape::Intersect(const Ray& ray, double tmin, double tmax, Hit& hit) const {
  RayInterval span;
  if (!Interval(ray, span)) return false;
  if (span.t0 > tmin && span.t0 < tmax) {
    hit.t = span.t0;
    hit.normal = span.normal0;
    return true;
  }
  if (span.t1 > tmin && span.t1 < tmax) {
    hit.t = span.t1;
    hit.normal = span.normal1;
    return true;
  }
  return false;
}

Aabb PrismShape::Bounds() const {
  Aabb box;
  for (const Vec3& v : vertices) {
    box.Extend(v);
    box.Extend(v + extrude);
  }
  return box;
}

bool PrismShape::Contains(const Vec3& p) const {
  for (std::size_t k = 0; k < normals.size(); ++k) {
    if (normals[k].dot(p) > offsets[k]) return false;
  }
  return true;
}

double PrismShape::Volume() const {
  return base_area * std::abs(extrude.dot(normals.back()));
}

}  // namespace asbuilt::sim
