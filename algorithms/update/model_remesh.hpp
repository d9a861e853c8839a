// RemeshModel: seed 001 §4.4's re-meshing of the model's tessellation M^S to the sector's
// resolution ("since M^S does not contain the same resolution of points as M* ... a re-meshing
// procedure is applied over M^S"), by CGAL PMP's isotropic remeshing (Botsch & Kobbelt 2004:
// split, collapse, flip, tangential relaxation, projection back onto the input), with the model's
// sharp edges kept: edges whose dihedral angle exceeds `feature_angle_deg` are constrained (split
// and collapsed only along themselves, never moved off) and the corners of those feature lines
// are fixed, so a planar-faced model keeps its shape and volume to round-off.
//
// Owns: the remeshing parameters, the feature detection feeding it, the optional box that limits
// the remeshing to the model's triangles near a sector (the others kept as they are), and the
// validity and volume checks of the result. The mesh type is model/solids' TriangleMesh.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <optional>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "algorithms/update/mesh_measures.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct RemeshParams {
  double target_edge = 0;   // metres, > 0 (the sector's MeanEdgeLength by the caller's choice)
  unsigned iterations = 3;  // CGAL's rounds of split / collapse / flip / relax / project
  double feature_angle_deg = 30;  // dihedral angle above which an edge is a sharp feature
  // Only the triangles whose box meets this box are remeshed (the patch's border kept in place,
  // the triangles beyond kept as they are; triangles much larger than the box are first remeshed
  // at a quarter of its smallest side, so that the fine pass covers about the box); none: all.
  std::optional<MeshBox> box;
};

struct RemeshReport {
  std::uint64_t triangles_in = 0, triangles_out = 0;
  std::uint64_t triangles_selected = 0;  // those the fine pass remeshed (all without a box)
  double coarse_edge = 0;  // with a box: the first pass's edge over the triangles meeting it (0:
                           // none, they were small enough already)
  std::uint64_t feature_edges = 0;  // sharp edges found in the input and constrained
  std::uint64_t fixed_corners = 0;  // vertices fixed: ends and bends of the feature lines
  double mean_edge_in = 0, mean_edge_out = 0;  // metres, over every edge of the mesh
  double volume_in = 0, volume_out = 0;        // signed volumes (triangle_mesh.hpp)
  double seconds = 0;                          // the remeshing alone
};

struct RemeshResult {
  TriangleMesh mesh;
  RemeshReport report;
};

// The mean length of the mesh's edges (each undirected edge once), metres; 0 without triangles.
double MeanEdgeLength(const TriangleMesh& mesh);

// `model` remeshed. kBadInput when the model is not a valid closed mesh (CheckMeshValidity's
// summary), kInvalidArgument for a target edge that is not positive and finite or a box that
// meets no triangle, kInternal when the result is not valid (the pathology named).
Result<RemeshResult> RemeshModel(const TriangleMesh& model, const RemeshParams& params);

}  // namespace asbuilt
