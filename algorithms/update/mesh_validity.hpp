// CheckMeshValidity: whether a triangle mesh may become a solid — seed 001 §3.2.2.2's regular mesh
// space M¹ (no duplicate, overlapping or intersecting faces; no unreferenced vertices; normals all
// pointing out; closed, each edge in exactly two triangles) — and, where it may not, which of
// Fig 3.3's pathologies it shows, by name, with counts and a few example elements.
//
// Owns: the validity report and the checks behind it (edge pairing, vertex fans, orientation and
// signed volume per shell, degenerate triangles, triangle–triangle intersections with CGAL's exact
// predicates over a box-intersection pass). The mesh type is asbuilt_model_solids' TriangleMesh
// (plain vertices and triangles; what the mesh files read into and a Solid tessellates to).
// Thread-safety: pure function; the report is a value.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// Fig 3.3 (b)–(f) first, then the remaining conditions of §3.2.2.2.
enum class MeshPathology {
  kUnreferencedVertices,     // (b) vertices no triangle uses
  kDanglingEdges,            // (c) edges of degenerate triangles that no real face has
  kGaps,                     // (d) border edges (in one triangle): holes; `loops` counts them
  kSelfIntersections,        // (e) pairs of triangles that cross, overlap or repeat each other
  kDanglingSections,         // (f) non-manifold edges (3+ triangles) and vertices (2+ fans)
  kInconsistentOrientation,  // edges two triangles traverse the same way (a flipped triangle)
  kInwardOrientation,        // closed, oriented shells whose signed volume is not positive
  kDegenerateTriangles,      // triangles repeating a vertex or with collinear corners
};
inline constexpr int kMeshPathologyCount = 8;

// "unreferenced vertices", "dangling edges", "gaps", "self-intersections", "dangling sections",
// "inconsistent orientation", "inward orientation", "degenerate triangles".
std::string_view MeshPathologyName(MeshPathology pathology);
// The JSON key: "unreferenced_vertices", ...
std::string_view MeshPathologyKey(MeshPathology pathology);

// One example element: a vertex, an edge (2 vertices), a triangle, or a pair of triangles.
struct MeshExample {
  std::vector<std::uint32_t> vertices;
  std::vector<std::uint32_t> triangles;
  Vec3 position{};  // the vertex, the edge's midpoint, the (first) triangle's centroid
};

struct PathologyFinding {
  MeshPathology pathology{};
  std::uint64_t count = 0;  // vertices, edges, edges + vertices, triangle pairs, shells, triangles
  std::uint64_t loops = 0;  // gaps only: the border edges' connected loops (holes)
  std::vector<MeshExample> examples;  // at most MeshValidityOptions::max_examples
};

struct MeshValidityReport {
  std::uint64_t vertices = 0, triangles = 0, edges = 0;
  std::uint64_t shells = 0;  // connected components of the non-degenerate triangles
  double signed_volume = 0;  // Σ a·(b×c)/6 over all triangles (eq. of the divergence theorem)
  std::array<PathologyFinding, kMeshPathologyCount> findings;  // indexed by MeshPathology

  const PathologyFinding& Of(MeshPathology pathology) const {
    return findings[static_cast<int>(pathology)];
  }
  bool Valid() const;
  // "gaps: 3 border edges in 1 loop; self-intersections: 2 triangle pairs" — the failed ones.
  std::string Summary() const;
};

struct MeshValidityOptions {
  int max_examples = 5;
};

// The report of `mesh`. kInvalidArgument when a triangle indexes past the vertices or a vertex is
// not finite (the mesh is not one at all, rather than a mesh with pathologies).
Result<MeshValidityReport> CheckMeshValidity(const TriangleMesh& mesh,
                                             const MeshValidityOptions& options = {});

}  // namespace asbuilt
