#include "algorithms/update/mesh_measures.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>
#include <vector>

#include "algorithms/model/solids/model_export.hpp"
#include "engine/formats/mesh_file_reader.hpp"

namespace asbuilt {
namespace {

using P = std::array<double, 3>;

P Sub(const P& a, const P& b) {
  return {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
}
P Cross(const P& a, const P& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

}  // namespace

MeshBox BoundingBox(const TriangleMesh& mesh) {
  MeshBox box;
  if (mesh.vertices.empty()) return box;
  box.min = box.max = mesh.vertices[0];
  for (const P& v : mesh.vertices)
    for (int k = 0; k < 3; ++k) {
      box.min[k] = std::min(box.min[k], v[k]);
      box.max[k] = std::max(box.max[k], v[k]);
    }
  return box;
}

double SurfaceArea(const TriangleMesh& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const P& a = mesh.vertices[t[0]];
    const P n = Cross(Sub(mesh.vertices[t[1]], a), Sub(mesh.vertices[t[2]], a));
    area += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
  return area;
}

double MeanEdgeLength(const TriangleMesh& mesh) {
  // Each undirected edge once: the directed edges (a, b) with a < b, and (b, a) of border edges
  // whose twin is missing, counted by sorting the keys.
  std::vector<std::uint64_t> keys;
  keys.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t a = t[k], b = t[(k + 1) % 3];
      keys.push_back(std::min(a, b) << 32 | std::max(a, b));
    }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  if (keys.empty()) return 0;
  double sum = 0;
  for (std::uint64_t key : keys) {
    const Vec3& a = mesh.vertices[key >> 32];
    const Vec3& b = mesh.vertices[key & 0xffffffffu];
    sum += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                     (a[2] - b[2]) * (a[2] - b[2]));
  }
  return sum / static_cast<double>(keys.size());
}

}  // namespace asbuilt
