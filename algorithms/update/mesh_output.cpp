#include "algorithms/update/mesh_output.hpp"

#include <filesystem>
#include <memory>

#include "algorithms/model/solids/model_export.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_solid.hpp"
#include "engine/formats/mesh_file_writer.hpp"
#include "engine/formats/output_file.hpp"

namespace asbuilt {

Status WriteSolidMesh(const TriangleMesh& mesh, const std::string& path, const std::string& comment,
                      int decimals) {
  ASBUILT_ASSIGN_OR_RETURN(const MeshFileFormat format, ParseMeshFileFormat(path));
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<OutputFile> out, OutputFile::Open(path));
  MeshFileWriter writer(*out, format, comment, decimals);
  ASBUILT_RETURN_IF_ERROR(
      writer.Begin(mesh.vertices.size(), mesh.triangles.size()).WithContext(path));
  for (const Vec3& v : mesh.vertices)
    ASBUILT_RETURN_IF_ERROR(writer.Vertex(v, 0.0f));
  for (const auto& t : mesh.triangles)
    ASBUILT_RETURN_IF_ERROR(writer.Face(t[0], t[1], t[2]));
  return out->Commit();
}

Result<SolidPartsWritten> WriteSolidParts(
    std::span<const std::pair<std::string, const TriangleMesh*>> parts, const std::string& output,
    bool layered, const std::string& comment) {
  SolidPartsWritten written;
  if (IsStepPath(output)) {
    std::vector<std::pair<std::string, Solid>> solids;
    for (const auto& [name, mesh] : parts) {
      Result<MeshSolid> made = MeshToSolid(*mesh);
      if (!made.ok()) return Status(made.status().code(), name + ": " + made.status().message());
      written.step_faces.push_back(made.value().faces);
      solids.emplace_back(name, std::move(made).value().solid);
    }
    ASBUILT_RETURN_IF_ERROR(WriteStepSolids(solids, output));
    written.files.push_back(output);
    return written;
  }
  for (const auto& [name, mesh] : parts) {
    const std::filesystem::path out(output);
    const std::string path = layered ? (out.parent_path() / (out.stem().string() + "-" + name +
                                                             out.extension().string()))
                                           .string()
                                     : output;
    ASBUILT_RETURN_IF_ERROR(WriteSolidMesh(*mesh, path, comment, 15));
    written.files.push_back(path);
  }
  return written;
}

}  // namespace asbuilt
