#include "tests/algorithms/registration/plane_meshes.hpp"

#include <cmath>
#include <map>

namespace asbuilt::testing {

void AddGrid(PlaneMesh& mesh, const Vec3& origin, const Vec3& u, const Vec3& v, int nu, int nv) {
  const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i <= nu; ++i) {
      const double a = static_cast<double>(i) / nu, b = static_cast<double>(j) / nv;
      mesh.vertices.push_back({origin[0] + a * u[0] + b * v[0], origin[1] + a * u[1] + b * v[1],
                               origin[2] + a * u[2] + b * v[2]});
    }
  const auto at = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (nu + 1) + i); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
}

PlaneMesh BoxMesh(double sx, double sy, double sz, double step) {
  const int n[3] = {static_cast<int>(std::lround(sx / step)),
                    static_cast<int>(std::lround(sy / step)),
                    static_cast<int>(std::lround(sz / step))};
  PlaneMesh mesh;
  std::map<std::array<int, 3>, std::uint32_t> index;
  const auto vertex = [&](std::array<int, 3> c) {
    const auto [it, added] = index.try_emplace(c, static_cast<std::uint32_t>(mesh.vertices.size()));
    if (added) mesh.vertices.push_back({c[0] * step, c[1] * step, c[2] * step});
    return it->second;
  };
  // Each face: the fixed axis and side, and two in-plane axes (a, b) with a × b outward.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      int a = (axis + 1) % 3, b = (axis + 2) % 3;  // a × b = +axis
      if (side == 0) std::swap(a, b);
      for (int j = 0; j < n[b]; ++j)
        for (int i = 0; i < n[a]; ++i) {
          const auto corner = [&](int di, int dj) {
            std::array<int, 3> c{};
            c[axis] = side * n[axis];
            c[a] = i + di;
            c[b] = j + dj;
            return vertex(c);
          };
          mesh.triangles.push_back({corner(0, 0), corner(1, 0), corner(1, 1)});
          mesh.triangles.push_back({corner(0, 0), corner(1, 1), corner(0, 1)});
        }
    }
  return mesh;
}

}  // namespace asbuilt::testing
