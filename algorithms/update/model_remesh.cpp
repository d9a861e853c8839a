// Seed 001 §4.4's re-meshing of M^S: the valid model into a CGAL Surface_mesh, its sharp edges
// (CGAL PMP detect_sharp_edges) constrained and the corners of their lines fixed, then CGAL PMP
// isotropic_remeshing over all triangles or those near a box, back into a TriangleMesh, checked.
#include "algorithms/update/model_remesh.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/detect_features.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Surface_mesh.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

#include "algorithms/update/mesh_validity.hpp"

namespace asbuilt {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VertexIndex = Mesh::Vertex_index;
using FaceIndex = Mesh::Face_index;
using EdgeIndex = Mesh::Edge_index;
namespace PMP = CGAL::Polygon_mesh_processing;

// REQUIRES: `model` valid (closed, manifold, oriented), so that every add_face succeeds.
Result<Mesh> ToSurfaceMesh(const TriangleMesh& model) {
  Mesh mesh;
  mesh.reserve(model.vertices.size(), model.triangles.size() * 3 / 2, model.triangles.size());
  for (const Vec3& v : model.vertices)
    mesh.add_vertex(Point(v[0], v[1], v[2]));
  for (std::size_t t = 0; t < model.triangles.size(); ++t) {
    const auto& tri = model.triangles[t];
    if (mesh.add_face(VertexIndex(tri[0]), VertexIndex(tri[1]), VertexIndex(tri[2])) ==
        Mesh::null_face())
      return Status::Internal("remesh: triangle " + std::to_string(t) +
                              " does not fit a manifold surface mesh");
  }
  return mesh;
}

TriangleMesh FromSurfaceMesh(const Mesh& mesh) {
  TriangleMesh out;
  std::vector<std::uint32_t> index(mesh.num_vertices() + mesh.number_of_removed_vertices(), 0);
  out.vertices.reserve(mesh.number_of_vertices());
  for (VertexIndex v : mesh.vertices()) {
    index[v.idx()] = static_cast<std::uint32_t>(out.vertices.size());
    const Point& p = mesh.point(v);
    out.vertices.push_back({p.x(), p.y(), p.z()});
  }
  out.triangles.reserve(mesh.number_of_faces());
  for (FaceIndex f : mesh.faces()) {
    std::array<std::uint32_t, 3> tri{};
    int k = 0;
    for (VertexIndex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      tri[k++] = index[v.idx()];
    out.triangles.push_back(tri);
  }
  return out;
}

// A vertex on feature edges stays put unless it lies inside a straight feature line: the ends of
// lines, their bends and the corners where three or more meet would otherwise be collapsed away
// or slid along a line, changing the model's shape.
std::uint64_t FixFeatureCorners(const Mesh& mesh, Mesh::Property_map<EdgeIndex, bool> feature,
                                Mesh::Property_map<VertexIndex, bool> fixed) {
  std::uint64_t count = 0;
  for (VertexIndex v : mesh.vertices()) {
    std::vector<Kernel::Vector_3> directions;
    for (auto h : CGAL::halfedges_around_target(mesh.halfedge(v), mesh))
      if (feature[mesh.edge(h)]) directions.push_back(mesh.point(mesh.source(h)) - mesh.point(v));
    bool corner = !directions.empty() && directions.size() != 2;
    if (directions.size() == 2) {
      const double cosine =
          directions[0] * directions[1] /
          std::sqrt(directions[0].squared_length() * directions[1].squared_length());
      corner = cosine > -1 + 1e-12;  // not opposite: a bend
    }
    fixed[v] = corner;
    count += corner ? 1 : 0;
  }
  return count;
}

bool BoxesMeet(const Mesh& mesh, FaceIndex f, const MeshBox& box) {
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (VertexIndex v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
    const Point& p = mesh.point(v);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  for (int a = 0; a < 3; ++a)
    if (hi[a] < box.min[a] || lo[a] > box.max[a]) return false;
  return true;
}

std::vector<FaceIndex> Select(const Mesh& mesh, const std::optional<MeshBox>& box) {
  std::vector<FaceIndex> selected;
  for (FaceIndex f : mesh.faces())
    if (!box || BoxesMeet(mesh, f, *box)) selected.push_back(f);
  return selected;
}

double LongestEdge(const Mesh& mesh, const std::vector<FaceIndex>& faces) {
  double longest = 0;
  for (FaceIndex f : faces)
    for (auto h : CGAL::halfedges_around_face(mesh.halfedge(f), mesh))
      longest = std::max(longest, std::sqrt(CGAL::squared_distance(mesh.point(mesh.source(h)),
                                                                   mesh.point(mesh.target(h)))));
  return longest;
}

}  // namespace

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

Result<RemeshResult> RemeshModel(const TriangleMesh& model, const RemeshParams& params) {
  if (!(params.target_edge > 0) || !std::isfinite(params.target_edge))
    return Status::InvalidArgument("remesh: the target edge length must be positive, not " +
                                   std::to_string(params.target_edge));
  ASBUILT_ASSIGN_OR_RETURN(const MeshValidityReport input, CheckMeshValidity(model));
  if (!input.Valid())
    return Status::BadInput("remesh: the model is not a valid closed mesh (seed 001 3.2.2.2): " +
                            input.Summary());
  ASBUILT_ASSIGN_OR_RETURN(Mesh mesh, ToSurfaceMesh(model));

  RemeshResult result;
  RemeshReport& report = result.report;
  report.triangles_in = model.triangles.size();
  report.volume_in = SignedVolume(model);
  report.mean_edge_in = MeanEdgeLength(model);

  auto feature = mesh.add_property_map<EdgeIndex, bool>("e:feature", false).first;
  auto fixed = mesh.add_property_map<VertexIndex, bool>("v:fixed", false).first;
  PMP::detect_sharp_edges(mesh, params.feature_angle_deg, feature);
  for (EdgeIndex e : mesh.edges())
    report.feature_edges += feature[e] ? 1 : 0;
  report.fixed_corners = FixFeatureCorners(mesh, feature, fixed);

  std::vector<FaceIndex> selected = Select(mesh, params.box);
  if (selected.empty())
    return Status::InvalidArgument("remesh: the box meets none of the model's " +
                                   std::to_string(model.triangles.size()) + " triangles");
  const auto remesh = [&](const std::vector<FaceIndex>& faces, double edge) {
    PMP::isotropic_remeshing(faces, edge, mesh,
                             CGAL::parameters::number_of_iterations(params.iterations)
                                 .edge_is_constrained_map(feature)
                                 .vertex_is_constrained_map(fixed)
                                 .protect_constraints(false));
  };
  const auto start = std::chrono::steady_clock::now();
  if (params.box) {
    // A model's triangles may be far larger than the box (a monument's face is two triangles):
    // those meeting it are first remeshed at a quarter of the box's smallest side, so that the
    // fine pass takes about the box rather than whole faces of the model.
    const MeshBox& box = *params.box;
    const double side =
        std::min({box.max[0] - box.min[0], box.max[1] - box.min[1], box.max[2] - box.min[2]});
    const double coarse = std::max(params.target_edge, side / 4);
    if (LongestEdge(mesh, selected) > 2 * coarse) {
      remesh(selected, coarse);
      report.coarse_edge = coarse;
      selected = Select(mesh, params.box);
    }
  }
  report.triangles_selected = selected.size();
  remesh(selected, params.target_edge);
  report.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  result.mesh = FromSurfaceMesh(mesh);
  report.triangles_out = result.mesh.triangles.size();
  report.volume_out = SignedVolume(result.mesh);
  report.mean_edge_out = MeanEdgeLength(result.mesh);
  ASBUILT_ASSIGN_OR_RETURN(const MeshValidityReport output, CheckMeshValidity(result.mesh));
  if (!output.Valid())
    return Status::Internal("remesh: the remeshed model is not valid: " + output.Summary());
  return result;
}

}  // namespace asbuilt
