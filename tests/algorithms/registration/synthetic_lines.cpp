#include "tests/algorithms/registration/synthetic_lines.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

namespace asbuilt::testing {
namespace {

Vec3 Add(const Vec3& a, const Vec3& b) {
  return {a[0] + b[0], a[1] + b[1], a[2] + b[2]};
}
Vec3 Sub(const Vec3& a, const Vec3& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
Vec3 Mul(const Vec3& a, double s) {
  return {a[0] * s, a[1] * s, a[2] * s};
}
double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}
Vec3 Unit(const Vec3& a) {
  return Mul(a, 1.0 / std::sqrt(Dot(a, a)));
}

}  // namespace

PlaneLine Segment(const Vec3& start, const Vec3& end) {
  PlaneLine line;
  line.start = start;
  line.end = end;
  line.direction = Unit(Sub(end, start));
  line.point = Sub(start, Mul(line.direction, Dot(start, line.direction)));
  return line;
}

void AddBox(LineScene& scene, const Vec3& centre, const Vec3& size, double yaw_degrees) {
  const double c = std::cos(yaw_degrees * std::numbers::pi / 180);
  const double s = std::sin(yaw_degrees * std::numbers::pi / 180);
  const Vec3 axes[3] = {{c, s, 0}, {-s, c, 0}, {0, 0, 1}};
  const auto first_plane = static_cast<std::uint32_t>(scene.planes.size());
  for (int k = 0; k < 3; ++k)
    for (int side : {-1, 1}) {
      SupportedPlane plane;
      plane.normal = Mul(axes[k], side);
      plane.centroid = Add(centre, Mul(axes[k], side * size[k] / 2));
      plane.offset = -Dot(plane.normal, plane.centroid);
      plane.points = 1000;
      scene.planes.push_back(plane);
    }
  auto corner = [&](int sx, int sy, int sz) {
    Vec3 p = centre;
    p = Add(p, Mul(axes[0], sx * size[0] / 2));
    p = Add(p, Mul(axes[1], sy * size[1] / 2));
    return Add(p, Mul(axes[2], sz * size[2] / 2));
  };
  // Edges along axis k at the four (±, ±) of the other two axes.
  for (int k = 0; k < 3; ++k) {
    const int u = (k + 1) % 3, v = (k + 2) % 3;
    for (int su : {-1, 1})
      for (int sv : {-1, 1}) {
        int lo[3], hi[3];
        lo[k] = -1;
        hi[k] = 1;
        lo[u] = hi[u] = su;
        lo[v] = hi[v] = sv;
        PlaneLine line = Segment(corner(lo[0], lo[1], lo[2]), corner(hi[0], hi[1], hi[2]));
        line.plane_a = first_plane + 2 * u + (su > 0);
        line.plane_b = first_plane + 2 * v + (sv > 0);
        line.angle_degrees = 90;
        scene.lines.push_back(line);
      }
  }
}

LineScene Room() {
  LineScene scene;
  AddBox(scene, {0, 0, 2}, {12, 8, 4}, 0);
  AddBox(scene, {3, 1.5, 2}, {0.6, 0.6, 4}, 0);     // pillar
  AddBox(scene, {-4, -3.4, 0.5}, {2, 0.6, 1}, 10);  // cabinet, turned
  AddBox(scene, {-1, 0, 3.8}, {0.3, 8, 0.4}, 0);    // ceiling beam across the room
  return scene;
}

LineScene PipeRack() {
  LineScene scene;
  // Bays of 6, 6 and 7 m; a stair tower at one end and a pump skid under the rack, so that no
  // half turn maps the rack onto itself.
  const double x[4] = {0, 6, 12, 19};
  for (int i = 0; i < 4; ++i)
    for (double y : {0.0, 4.0})
      AddBox(scene, {x[i], y, 3}, {0.3, 0.3, 6}, 0);
  for (double y : {0.0, 4.0})
    AddBox(scene, {9.5, y, 4}, {19.3, 0.2, 0.3}, 0);
  for (int i = 0; i < 4; ++i)
    AddBox(scene, {x[i], 2, 5 + 0.4 * (i % 2)}, {0.2, 4.3, 0.3}, 0);
  AddBox(scene, {7, 2, 0.6}, {1.5, 1.0, 1.2}, 25);
  AddBox(scene, {-2.5, 1, 2.5}, {2.5, 2, 5}, 0);
  return scene;
}

LineScene Corridor() {
  LineScene scene;
  for (double y : {-1.0, 1.0})
    for (double z : {0.0, 3.0})
      scene.lines.push_back(Segment({-20, y, z}, {20, y, z}));
  return scene;
}

LineScene SymmetricBox() {
  LineScene scene;
  AddBox(scene, {0, 0, 1.5}, {10, 6, 3}, 0);
  return scene;
}

RigidTransform Pose(const Vec3& axis, double degrees, const Vec3& translation) {
  return FromAxisAngle(axis, degrees, translation).value();
}

LineScene Transformed(const LineScene& scene, const RigidTransform& transform) {
  LineScene out = scene;
  for (PlaneLine& line : out.lines) {
    const PlaneLine moved = Segment(Apply(transform, line.start), Apply(transform, line.end));
    line.start = moved.start;
    line.end = moved.end;
    line.direction = Rotate(transform, line.direction);
    line.point = Sub(moved.start, Mul(line.direction, Dot(moved.start, line.direction)));
  }
  for (SupportedPlane& plane : out.planes) {
    plane.normal = Rotate(transform, plane.normal);
    plane.centroid = Apply(transform, plane.centroid);
    plane.offset = -Dot(plane.normal, plane.centroid);
  }
  return out;
}

void AddNoise(LineScene& scene, double angle_sigma, double offset_sigma, double end_jitter,
              std::mt19937& rng) {
  std::normal_distribution<double> normal(0, 1);
  std::uniform_real_distribution<double> uniform(-end_jitter, end_jitter);
  for (PlaneLine& line : scene.lines) {
    const Vec3 d = line.direction;
    const Vec3 mid = Mul(Add(line.start, line.end), 0.5);
    const double half = 0.5 * std::sqrt(Dot(Sub(line.end, line.start), Sub(line.end, line.start)));
    const Vec3 turned = Unit(
        Add(d, {angle_sigma * normal(rng), angle_sigma * normal(rng), angle_sigma * normal(rng)}));
    Vec3 shift{offset_sigma * normal(rng), offset_sigma * normal(rng), offset_sigma * normal(rng)};
    shift = Sub(shift, Mul(turned, Dot(shift, turned)));
    const Vec3 centre = Add(mid, shift);
    const double a = -half + uniform(rng), b = half + uniform(rng);
    const PlaneLine moved = Segment(Add(centre, Mul(turned, a)), Add(centre, Mul(turned, b)));
    line.start = moved.start;
    line.end = moved.end;
    line.direction = moved.direction;
    line.point = moved.point;
  }
}

void AddOutlierLines(LineScene& scene, int count, std::mt19937& rng) {
  std::uniform_real_distribution<double> box(-10, 10), length(1, 5);
  std::normal_distribution<double> normal(0, 1);
  for (int k = 0; k < count; ++k) {
    const Vec3 start{box(rng), box(rng), box(rng) * 0.2 + 2};
    const Vec3 d = Unit({normal(rng), normal(rng), normal(rng)});
    scene.lines.push_back(Segment(start, Add(start, Mul(d, length(rng)))));
  }
}

std::vector<std::uint32_t> KeepWhereX(LineScene& scene, double min_x) {
  std::vector<PlaneLine> kept;
  std::vector<std::uint32_t> index;
  for (std::uint32_t k = 0; k < scene.lines.size(); ++k) {
    const PlaneLine& line = scene.lines[k];
    if ((line.start[0] + line.end[0]) / 2 >= min_x) {
      kept.push_back(line);
      index.push_back(k);
    }
  }
  scene.lines = std::move(kept);
  return index;
}

std::vector<std::uint32_t> Shuffle(LineScene& scene, std::mt19937& rng) {
  std::vector<std::uint32_t> order(scene.lines.size());
  std::iota(order.begin(), order.end(), 0u);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<PlaneLine> lines;
  for (std::uint32_t k : order)
    lines.push_back(scene.lines[k]);
  scene.lines = std::move(lines);
  return order;
}

}  // namespace asbuilt::testing
