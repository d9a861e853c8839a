#include "algorithms/update/mesh_output.hpp"

#include <memory>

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

}  // namespace asbuilt
