#include "algorithms/update/closed_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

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

std::string Extension(const std::string& path) {
  const auto dot = path.rfind('.');
  if (dot == std::string::npos) return {};
  std::string e = path.substr(dot + 1);
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

}  // namespace

MeshBox BoundingBox(const ClosedMesh& mesh) {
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

double SurfaceArea(const ClosedMesh& mesh) {
  double area = 0;
  for (const auto& t : mesh.triangles) {
    const P& a = mesh.vertices[t[0]];
    const P n = Cross(Sub(mesh.vertices[t[1]], a), Sub(mesh.vertices[t[2]], a));
    area += 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  }
  return area;
}

double SignedVolume(const ClosedMesh& mesh) {
  double six = 0;
  for (const auto& t : mesh.triangles) {
    const P& a = mesh.vertices[t[0]];
    const P bc = Cross(mesh.vertices[t[1]], mesh.vertices[t[2]]);
    six += a[0] * bc[0] + a[1] * bc[1] + a[2] * bc[2];
  }
  return six / 6;
}

std::uint64_t UnpairedEdges(const ClosedMesh& mesh) {
  // Directed edge (a, b) counts +1 under key (min, max) with the sign of its direction; a closed
  // oriented manifold has each undirected edge once each way.
  struct Use {
    std::uint32_t forward = 0, backward = 0;
  };
  std::unordered_map<std::uint64_t, Use> edges;
  edges.reserve(mesh.triangles.size() * 2);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = t[k], b = t[(k + 1) % 3];
      Use& use = edges[(std::uint64_t{std::min(a, b)} << 32) | std::max(a, b)];
      (a < b ? use.forward : use.backward) += 1;
    }
  std::uint64_t unpaired = 0;
  for (const auto& [key, use] : edges) {
    const std::uint32_t paired = std::min({use.forward, use.backward, 1u});
    unpaired += use.forward + use.backward - 2 * paired;
  }
  return unpaired;
}

Result<LoadedMesh> LoadClosedMesh(const std::string& path, const ClosedMeshLoadOptions& options) {
  LoadedMesh loaded;
  const std::string extension = Extension(path);
  if (extension == "step" || extension == "stp") {
    std::size_t solids = 0;
    ASBUILT_ASSIGN_OR_RETURN(TriangleMesh mesh, ReadStepMesh(path, options.chordal_tolerance,
                                                             options.angular_tolerance, &solids));
    loaded.solids = solids;
    loaded.mesh.vertices = std::move(mesh.vertices);
    loaded.mesh.triangles = std::move(mesh.triangles);
    loaded.format = "step";
  } else {
    ASBUILT_ASSIGN_OR_RETURN(MeshFileData data, ReadMeshFile(path));
    loaded.mesh.vertices = std::move(data.vertices);
    loaded.mesh.triangles = std::move(data.triangles);
    loaded.dropped = data.degenerate_dropped;
    loaded.format = extension;
  }
  if (loaded.mesh.triangles.empty())
    return Status::BadInput(path + ": the file holds no triangles");
  return loaded;
}

}  // namespace asbuilt
