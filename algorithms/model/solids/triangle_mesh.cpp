#include "algorithms/model/solids/triangle_mesh.hpp"

#include <map>
#include <unordered_map>
#include <utility>

namespace asbuilt {

void TriangleMesh::Append(const TriangleMesh& other) {
  const auto base = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  triangles.reserve(triangles.size() + other.triangles.size());
  for (const auto& t : other.triangles)
    triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

std::uint64_t CountUnpairedEdges(const TriangleMesh& mesh) {
  // Each directed edge a→b counts +1 under key (a, b); its twin b→a must cancel it.
  std::unordered_map<std::uint64_t, int> uses;
  uses.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      const std::uint64_t forward = (std::uint64_t{a} << 32) | b;
      ++uses[forward];
    }
  }
  std::uint64_t unpaired = 0;
  for (const auto& [key, count] : uses) {
    const std::uint64_t twin = (key << 32) | (key >> 32);
    const auto found = uses.find(twin);
    const int twins = found == uses.end() ? 0 : found->second;
    if (count != 1 || twins != 1) unpaired += static_cast<std::uint64_t>(count);
  }
  return unpaired;
}

double SignedVolume(const TriangleMesh& mesh) {
  double sum = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[t[0]];
    const Vec3& b = mesh.vertices[t[1]];
    const Vec3& c = mesh.vertices[t[2]];
    sum += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
           a[2] * (b[0] * c[1] - b[1] * c[0]);
  }
  return sum / 6;
}

TriangleMesh WeldIdentical(const TriangleMesh& mesh) {
  TriangleMesh welded;
  std::map<Vec3, std::uint32_t> index;
  std::vector<std::uint32_t> remap(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const auto [at, inserted] =
        index.emplace(mesh.vertices[i], static_cast<std::uint32_t>(welded.vertices.size()));
    if (inserted) welded.vertices.push_back(mesh.vertices[i]);
    remap[i] = at->second;
  }
  welded.triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles)
    welded.triangles.push_back({remap[t[0]], remap[t[1]], remap[t[2]]});
  return welded;
}

}  // namespace asbuilt
