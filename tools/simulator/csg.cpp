#include "tools/simulator/csg.hpp"

#include <cmath>
#include <utility>

namespace asbuilt::sim {
namespace {

bool BoxInterval(const BoxShape& s, const Ray& ray, RayInterval& out) {
  const Vec3 o = s.rotation.transpose() * (ray.origin - s.center);
  const Vec3 d = s.rotation.transpose() * ray.direction;
  out.t0 = -kInfinity;
  out.t1 = kInfinity;
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0) {
      if (std::abs(o[k]) > s.half[k]) return false;
      continue;
    }
    double t0 = (-s.half[k] - o[k]) / d[k];
    double t1 = (s.half[k] - o[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    // Entering through the face the ray heads into: its outward normal opposes the direction.
    const Vec3 facing = s.rotation.col(k) * (d[k] > 0 ? 1.0 : -1.0);
    if (t0 > out.t0) {
      out.t0 = t0;
      out.normal0 = -facing;
    }
    if (t1 < out.t1) {
      out.t1 = t1;
      out.normal1 = facing;
    }
  }
  return out.t0 <= out.t1;
}

bool SphereInterval(const SphereShape& s, const Ray& ray, RayInterval& out) {
  const Vec3 oc = ray.origin - s.center;
  double roots[2];
  if (SolveQuadratic(1.0, 2.0 * oc.dot(ray.direction), oc.squaredNorm() - s.radius * s.radius,
                     roots) < 2)
    return false;
  out.t0 = roots[0];
  out.t1 = roots[1];
  out.normal0 = (oc + roots[0] * ray.direction) / s.radius;
  out.normal1 = (oc + roots[1] * ray.direction) / s.radius;
  return true;
}

}  // namespace

bool IsCutterShape(const Shape& shape) {
  return std::holds_alternative<BoxShape>(shape) || std::holds_alternative<SphereShape>(shape) ||
         std::holds_alternative<PrismShape>(shape);
}

bool IsClosedSolid(const Shape& shape) {
  if (const auto* c = std::get_if<CylinderShape>(&shape)) return c->caps;
  return IsCutterShape(shape) || std::holds_alternative<HeightFieldShape>(shape);
}

bool CutterInterval(const Shape& shape, const Ray& ray, RayInterval& out) {
  if (const auto* box = std::get_if<BoxShape>(&shape)) return BoxInterval(*box, ray, out);
  if (const auto* sphere = std::get_if<SphereShape>(&shape))
    return SphereInterval(*sphere, ray, out);
  return std::get<PrismShape>(shape).Interval(ray, out);
}

bool SolidContains(const Shape& shape, const Vec3& p) {
  if (const auto* box = std::get_if<BoxShape>(&shape)) {
    const Vec3 local = box->rotation.transpose() * (p - box->center);
    return (local.cwiseAbs().array() <= box->half.array()).all();
  }
  if (const auto* sphere = std::get_if<SphereShape>(&shape))
    return (p - sphere->center).squaredNorm() <= sphere->radius * sphere->radius;
  if (const auto* prism = std::get_if<PrismShape>(&shape)) return prism->Contains(p);
  if (const auto* c = std::get_if<CylinderShape>(&shape)) {
    const double along = (p - c->start).dot(c->axis);
    return along >= 0 && along <= c->length &&
           (p - c->start - along * c->axis).squaredNorm() <= c->radius * c->radius;
  }
  const auto& field = std::get<HeightFieldShape>(shape);
  const Vec3 local = field.rotation.transpose() * (p - field.origin);
  if (local.x() < 0 || local.y() < 0 || local.x() > field.size.x() || local.y() > field.size.y())
    return false;
  return local.z() >= -field.base && local.z() <= field.SurfaceHeight(local.x(), local.y());
}

Status ValidateSubtractions(const std::vector<SceneObject>& objects) {
  for (std::size_t i = 0; i < objects.size(); ++i) {
    const SceneObject& object = objects[i];
    if (object.subtract_from.empty()) continue;
    const std::string who = "object " + std::to_string(i);
    if (!IsCutterShape(object.shape))
      return Status::BadInput(who + ": a " + ShapeTypeName(object.shape) +
                              " cannot subtract (only a box, sphere or prism)");
    for (std::uint32_t target : object.subtract_from) {
      if (target >= objects.size())
        return Status::BadInput(who + ": subtract_from names object " + std::to_string(target) +
                                " of " + std::to_string(objects.size()));
      if (target == i) return Status::BadInput(who + ": subtract_from names itself");
      if (!objects[target].subtract_from.empty())
        return Status::BadInput(who + ": subtract_from names object " + std::to_string(target) +
                                ", itself a subtracting object");
      if (!IsClosedSolid(objects[target].shape))
        return Status::BadInput(who + ": subtract_from names object " + std::to_string(target) +
                                ", a " + ShapeTypeName(objects[target].shape) +
                                " (not a closed solid)");
    }
  }
  return Status::Ok();
}

}  // namespace asbuilt::sim
