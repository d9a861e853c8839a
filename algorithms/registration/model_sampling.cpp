#include "algorithms/registration/model_sampling.hpp"

#include <algorithm>
#include <cmath>

#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

struct Frame {  // a triangle in the plane of its longest edge: p0 + x·e1 + y·e2
  Vec3 p0, e1, e2, normal;
  double length = 0, apex_x = 0, height = 0;  // the longest edge, the third vertex at (apex_x, h)
  bool valid = false;
};

using vec3::Dot;
using vec3::Sub;

Frame FrameOf(const Vec3& a, const Vec3& b, const Vec3& c) {
  Frame f;
  const Vec3 u = Sub(b, a), w = Sub(c, a);
  Vec3 n{u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
  const double norm = std::sqrt(Dot(n, n));
  if (!(norm > 1e-12)) return f;
  for (double& x : n)
    x /= norm;
  f.normal = n;
  // The longest edge p0 → p1 as the x axis, the third vertex above it.
  const std::array<Vec3, 3> v{a, b, c};
  int k = 0;
  double longest = -1;
  for (int e = 0; e < 3; ++e) {
    const Vec3 d = Sub(v[(e + 1) % 3], v[e]);
    if (Dot(d, d) > longest) longest = Dot(d, d), k = e;
  }
  f.p0 = v[k];
  const Vec3 d = Sub(v[(k + 1) % 3], v[k]), apex = Sub(v[(k + 2) % 3], v[k]);
  f.length = std::sqrt(longest);
  for (int i = 0; i < 3; ++i)
    f.e1[i] = d[i] / f.length;
  f.apex_x = Dot(apex, f.e1);
  Vec3 up{apex[0] - f.apex_x * f.e1[0], apex[1] - f.apex_x * f.e1[1], apex[2] - f.apex_x * f.e1[2]};
  f.height = std::sqrt(Dot(up, up));
  if (!(f.height > 1e-12)) return f;
  for (int i = 0; i < 3; ++i)
    f.e2[i] = up[i] / f.height;
  f.valid = true;
  return f;
}

// Calls emit(x, y) for the grid points (cell centres `spacing` apart) inside the triangle (0, 0),
// (length, 0), (apex_x, height); the centroid where no cell centre falls inside. Returns the count.
template <typename Emit>
std::size_t Grid(const Frame& f, double spacing, Emit&& emit) {
  std::size_t count = 0;
  for (double y = spacing / 2; y < f.height; y += spacing) {
    // The triangle's row at height y spans x from the left edge to the right edge.
    const double t = y / f.height;
    const double x0 = t * f.apex_x, x1 = f.length + t * (f.apex_x - f.length);
    for (double x = spacing / 2; x < f.length; x += spacing)
      if (x >= x0 && x <= x1) {
        emit(x, y);
        ++count;
      }
  }
  if (count == 0) {
    emit((f.length + f.apex_x) / 3, f.height / 3);
    count = 1;
  }
  return count;
}

}  // namespace

std::size_t CountTriangleSamples(std::span<const Vec3> vertices,
                                 std::span<const std::array<std::uint32_t, 3>> triangles,
                                 double spacing) {
  std::size_t total = 0;
  for (const auto& t : triangles) {
    const Frame f = FrameOf(vertices[t[0]], vertices[t[1]], vertices[t[2]]);
    if (f.valid) total += Grid(f, spacing, [](double, double) {});
  }
  return total;
}

ScanCloud SampleTriangles(std::span<const Vec3> vertices,
                          std::span<const std::array<std::uint32_t, 3>> triangles, double spacing,
                          std::size_t max_points) {
  ScanCloud cloud;
  while (CountTriangleSamples(vertices, triangles, spacing) >
             std::max<std::size_t>(max_points, 1) &&
         spacing < 1e6)
    spacing *= std::sqrt(2.0);
  cloud.voxel = spacing;
  for (const auto& t : triangles) {
    const Frame f = FrameOf(vertices[t[0]], vertices[t[1]], vertices[t[2]]);
    if (!f.valid) {
      ++cloud.no_normal_skipped;
      continue;
    }
    const Vec3f n{static_cast<float>(f.normal[0]), static_cast<float>(f.normal[1]),
                  static_cast<float>(f.normal[2])};
    Grid(f, spacing, [&](double x, double y) {
      Vec3f p;
      for (int i = 0; i < 3; ++i)
        p[i] = static_cast<float>(f.p0[i] + x * f.e1[i] + y * f.e2[i]);
      cloud.points.push_back(p);
      cloud.normals.push_back(n);
    });
  }
  return cloud;
}

}  // namespace asbuilt
