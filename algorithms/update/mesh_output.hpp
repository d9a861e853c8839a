// WriteSolidMesh: a TriangleMesh of the update (a remeshed model, a closed region G*) written as
// OFF, OBJ, PLY or STL by its extension through engine/formats' MeshFileWriter, the one writer of
// each mesh format; the counterpart of mesh_input.hpp's ReadSolidMesh.
// Thread-safety: pure function (writes one file).
#pragma once

#include <string>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// `mesh` to `path` (.off .obj .ply .stl by its extension), coordinates to `decimals`
// decimals in the text formats (9: nanometres, so that a model's volume survives the round trip
// to 1e-9 relative); the file is only left when complete. kInvalidArgument for another extension.
Status WriteSolidMesh(const TriangleMesh& mesh, const std::string& path, const std::string& comment,
                      int decimals = 9);

}  // namespace asbuilt
