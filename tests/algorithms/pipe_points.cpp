#include "tests/algorithms/pipe_points.hpp"

#include <cmath>

namespace asbuilt::testing {

void AddBand(std::vector<Vec3>& points, double radius, double x0, double x1, double a0, double a1,
             double step, double z) {
  int k = 0;
  for (double x = x0; x <= x1; x += step)
    for (double a = a0; a <= a1; a += step / radius) {
      const double r = radius + 0.001 * std::sin(12.9898 * ++k);
      points.push_back({x, r * std::cos(a), z + r * std::sin(a)});
    }
}

void AddFace(std::vector<Vec3>& points, double x, double r0, double r1, double a0, double a1,
             double z) {
  for (double r = r0; r <= r1; r += 0.01)
    AddBand(points, r, x, x, a0, a1, 0.015, z);
}

Vec3 PointAbout(double x, double radius, double angle, double z) {
  return {x, radius * std::cos(angle), z + radius * std::sin(angle)};
}

PointsInBox PointsInBoxOf(const std::vector<Vec3>& points) {
  return [&points](const Vec3& lo, const Vec3& hi) {
    std::vector<Vec3> in;
    for (const Vec3& q : points)
      if (q[0] >= lo[0] && q[0] <= hi[0] && q[1] >= lo[1] && q[1] <= hi[1] && q[2] >= lo[2] &&
          q[2] <= hi[2])
        in.push_back(q);
    return in;
  };
}

ModelInputPrimitive AlongX(std::uint32_t label, double x0, double x1, double od, double z,
                           double z_offset) {
  ModelInputPrimitive p;
  p.label = label;
  p.surface.type = PrimitiveType::kCylinder;
  p.surface.axis_point = {x0, 0, z + z_offset};
  p.surface.axis_dir = {1, 0, 0};
  p.surface.radius = 0.5 * od;
  p.axial_max = x1 - x0;
  p.points = 8000;
  return p;
}

ModelInputPrimitive CylinderBetween(std::uint32_t scan, std::uint32_t label, const Vec3& a,
                                    const Vec3& b, double od, std::uint64_t points) {
  ModelInputPrimitive p;
  p.scan_id = scan;
  p.label = label;
  p.surface.type = PrimitiveType::kCylinder;
  const double length = std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
  p.surface.axis_point = a;
  p.surface.axis_dir = {(b[0] - a[0]) / length, (b[1] - a[1]) / length, (b[2] - a[2]) / length};
  p.surface.radius = 0.5 * od;
  p.axial_min = 0;
  p.axial_max = length;
  p.points = points;
  return p;
}

}  // namespace asbuilt::testing
