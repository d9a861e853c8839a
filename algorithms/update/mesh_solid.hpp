// MeshToSolid: seed 001 §4.7's mesh-to-solid operator M→S, defined only on the regular mesh space
// M¹ (§3.2.2.2): the mesh is checked first (mesh_validity.hpp) and refused, naming its
// pathologies, unless valid; a valid one is built into an OCCT solid on the mesh's own topology
// (model/solids/mesh_brep.hpp: coplanar triangles merged into planar faces) whose volume equals
// the mesh's signed volume, and may be written as STEP.
//
// Owns: the gate between the validity report and the B-rep build. Thread-safety: pure functions
// (STEP writes are serialised inside asbuilt_model_solids).
#pragma once

#include <cstdint>
#include <string>

#include "algorithms/model/solids/solid.hpp"
#include "algorithms/model/solids/triangle_mesh.hpp"
#include "algorithms/update/mesh_validity.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct MeshSolid {
  Solid solid;
  MeshValidityReport report;       // valid
  std::uint64_t faces = 0;         // the B-rep's planar faces
  std::uint64_t merged_faces = 0;  // of them, faces of several coplanar triangles
};

// The solid of `mesh`. kBadInput "mesh is not in M1 (seed 001 §3.2.2.2): gaps: 3 border
// edges in 1 loop; …" when it fails validity (kInvalidArgument when it is not a mesh); kUnsupported
// when OCCT cannot build it or the solid fails its check or volume.
Result<MeshSolid> MeshToSolid(const TriangleMesh& mesh);

// MeshToSolid, then the solid written to `step_path` as one product named `name`.
Result<MeshSolid> MeshToStep(const TriangleMesh& mesh, const std::string& name,
                             const std::string& step_path);

}  // namespace asbuilt
