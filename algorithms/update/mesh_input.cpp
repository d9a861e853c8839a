#include "algorithms/update/mesh_input.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "algorithms/model/solids/model_export.hpp"
#include "engine/formats/mesh_file_reader.hpp"

namespace asbuilt {
namespace {

std::string LowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext;
}

Result<SolidMesh> ReadStep(const std::string& path, double chordal) {
  SolidMesh out;
  out.format = "step";
  std::size_t solids = 0;
  ASBUILT_ASSIGN_OR_RETURN(out.mesh, ReadStepMesh(path, chordal, 0.5, &solids));
  out.step_solids = solids;
  return out;
}

bool IsMeshOrStepExtension(const std::string& ext) {
  return ext == ".off" || ext == ".obj" || ext == ".ply" || ext == ".stl" || ext == ".step" ||
         ext == ".stp";
}

}  // namespace

bool IsStepPath(const std::string& path) {
  const std::string ext = LowerExtension(path);
  return ext == ".step" || ext == ".stp";
}

Result<std::vector<std::string>> LayerFiles(const std::vector<std::string>& given) {
  if (given.size() != 1 || !std::filesystem::is_directory(given[0])) return given;
  std::vector<std::string> paths;
  for (const auto& entry : std::filesystem::directory_iterator(given[0]))
    if (IsMeshOrStepExtension(LowerExtension(entry.path().string())))
      paths.push_back(entry.path().string());
  std::sort(paths.begin(), paths.end());
  if (paths.empty())
    return Status::BadInput(given[0] +
                            ": no layer files (.off .obj .ply .stl .step) in the folder");
  return paths;
}

Result<SolidMesh> ReadSolidMesh(const std::string& path, double chordal) {
  if (IsStepPath(path)) return ReadStep(path, chordal);
  const std::string ext = LowerExtension(path);
  ASBUILT_ASSIGN_OR_RETURN(MeshFileData data, ReadMeshFile(path));
  SolidMesh out;
  out.format = ext.substr(1);
  out.mesh.vertices = std::move(data.vertices);
  out.mesh.triangles = std::move(data.triangles);
  out.degenerate_dropped = data.degenerate_dropped;
  out.elements_skipped = data.elements_skipped;
  return out;
}

Result<MeshValidityReport> CheckSolidMesh(const SolidMesh& input,
                                          const MeshValidityOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(MeshValidityReport report, CheckMeshValidity(input.mesh, options));
  report.findings[static_cast<int>(MeshPathology::kDegenerateTriangles)].count +=
      input.degenerate_dropped;
  report.triangles += input.degenerate_dropped;
  return report;
}

}  // namespace asbuilt
