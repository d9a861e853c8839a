// WriteSolidMesh: a TriangleMesh of the update (a remeshed model, a closed region G*) written as
// OFF, OBJ, PLY or STL by its extension through engine/formats' MeshFileWriter, the one writer of
// each mesh format; the counterpart of mesh_input.hpp's ReadSolidMesh.
// Thread-safety: pure function (writes one file).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// `mesh` to `path` (.off .obj .ply .stl by its extension), coordinates to `decimals`
// decimals in the text formats (9: nanometres, so that a model's volume survives the round trip
// to 1e-9 relative); the file is only left when complete. kInvalidArgument for another extension.
Status WriteSolidMesh(const TriangleMesh& mesh, const std::string& path, const std::string& comment,
                      int decimals = 9);

// An updated solid's parts — H, or each layer's H_k, named — to `output`: a STEP file (.step
// .stp: one named solid per part, each through MeshToSolid, §4.7) or mesh files (one part:
// `output`; a layered model (`layered`): OUT-stem-<name>.ext per part), coordinates to 15
// decimals so that the corefinement's intersection points are not moved (6 could make H
// self-intersect). Errors name the part.
struct SolidPartsWritten {
  std::vector<std::string> files;
  std::vector<std::uint64_t> step_faces;  // per part, STEP only
};
Result<SolidPartsWritten> WriteSolidParts(
    std::span<const std::pair<std::string, const TriangleMesh*>> parts, const std::string& output,
    bool layered, const std::string& comment);

}  // namespace asbuilt
