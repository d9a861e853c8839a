#include "algorithms/update/mesh_solid.hpp"

#include "algorithms/model/solids/mesh_brep.hpp"
#include "algorithms/model/solids/model_export.hpp"

namespace asbuilt {

Result<MeshSolid> MeshToSolid(const TriangleMesh& mesh) {
  ASBUILT_ASSIGN_OR_RETURN(MeshValidityReport report, CheckMeshValidity(mesh));
  if (!report.Valid())
    return Status::BadInput("mesh is not in M1 (seed 001 3.2.2.2), no solid made: " +
                            report.Summary());
  ASBUILT_ASSIGN_OR_RETURN(MeshBrepSolid made, MeshBrep(mesh));
  return MeshSolid{std::move(made.solid), std::move(report), made.faces, made.merged_faces};
}

Result<MeshSolid> MeshToStep(const TriangleMesh& mesh, const std::string& name,
                             const std::string& step_path) {
  ASBUILT_ASSIGN_OR_RETURN(MeshSolid made, MeshToSolid(mesh));
  ASBUILT_RETURN_IF_ERROR(WriteStepSolid(made.solid, name, step_path));
  return made;
}

}  // namespace asbuilt
