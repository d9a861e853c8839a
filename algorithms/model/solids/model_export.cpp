// ExportModel: the features that are parts of their own made into solids, then written as a
// STEP assembly (model_step.cpp) or one tessellated mesh (engine/formats' mesh writer).
#include "algorithms/model/solids/model_export.hpp"

#include <filesystem>
#include <memory>
#include <unordered_map>

#include "algorithms/model/solids/model_step.hpp"
#include "engine/formats/mesh_file_writer.hpp"
#include "engine/formats/output_file.hpp"

namespace asbuilt {

Result<ModelFileFormat> ParseModelFileFormat(std::string_view name) {
  std::string_view extension = name;
  if (const auto dot = name.rfind('.'); dot != std::string_view::npos)
    extension = name.substr(dot + 1);
  if (extension == "step" || extension == "stp") return ModelFileFormat::kStep;
  if (extension == "stl") return ModelFileFormat::kStl;
  if (extension == "obj") return ModelFileFormat::kObj;
  if (extension == "off") return ModelFileFormat::kOff;
  if (extension == "ply") return ModelFileFormat::kPly;
  return Status::InvalidArgument("'" + std::string(name) +
                                 "' names no model format (step, stp, stl, obj, off, ply)");
}

namespace {

MeshFileFormat MeshFormat(ModelFileFormat format) {
  switch (format) {
    case ModelFileFormat::kStl:
      return MeshFileFormat::kStl;
    case ModelFileFormat::kObj:
      return MeshFileFormat::kObj;
    case ModelFileFormat::kOff:
      return MeshFileFormat::kOff;
    default:
      return MeshFileFormat::kPly;
  }
}

Status WriteMesh(const std::vector<const Feature*>& features, const std::vector<Solid>& solids,
                 const std::string& path, ModelFileFormat format, const ModelExportOptions& options,
                 ModelExportReport& report) {
  std::vector<TriangleMesh> meshes;
  for (std::size_t i = 0; i < solids.size(); ++i) {
    auto mesh = solids[i].Tessellate(options.chordal_tolerance, options.angular_tolerance);
    if (!mesh.ok()) return mesh.status().WithContext(path + ": " + DescribeFeature(*features[i]));
    report.vertices += mesh->vertices.size();
    report.triangles += mesh->triangles.size();
    meshes.push_back(std::move(mesh).value());
  }
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<OutputFile> out, OutputFile::Open(path));
  // Micrometres: three decimals finer than the millimetre chordal tolerances meshes are made at.
  MeshFileWriter writer(
      *out, MeshFormat(format),
      "asbuilt model " + options.model_name + ": " + std::to_string(features.size()) + " features",
      6);
  ASBUILT_RETURN_IF_ERROR(writer.Begin(report.vertices, report.triangles).WithContext(path));
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const auto intensity = static_cast<float>(features[i]->id);
    for (const Vec3& v : meshes[i].vertices)
      ASBUILT_RETURN_IF_ERROR(writer.Vertex(v, intensity));
  }
  std::uint64_t base = 0;
  for (const TriangleMesh& mesh : meshes) {
    for (const auto& t : mesh.triangles)
      ASBUILT_RETURN_IF_ERROR(writer.Face(base + t[0], base + t[1], base + t[2]));
    base += mesh.vertices.size();
  }
  ASBUILT_RETURN_IF_ERROR(out->Commit());
  report.bytes = out->bytes();
  return Status::Ok();
}

}  // namespace

Result<ModelExportReport> ExportModel(std::span<const Feature> model, const std::string& path,
                                      ModelFileFormat format, const ModelExportOptions& options) {
  ModelExportReport report;
  report.features = model.size();
  if (format == ModelFileFormat::kStep && path == "-")
    return Status::InvalidArgument("STEP is written to a file (OCCT's writer), not to '-'");
  std::unordered_map<std::uint64_t, const Feature*> by_id;
  for (const Feature& feature : model) {
    if (!by_id.emplace(feature.id, &feature).second)
      return Status::InvalidArgument(path + ": the model has two features with id " +
                                     std::to_string(feature.id));
  }
  const FeatureLookup lookup = [&by_id](std::uint64_t id) -> const Feature* {
    const auto found = by_id.find(id);
    return found == by_id.end() ? nullptr : found->second;
  };
  std::vector<const Feature*> parts;
  std::vector<Solid> solids;
  for (const Feature& feature : model) {
    if (feature.consumed_by != 0) {
      ++report.consumed;
      continue;
    }
    auto solid = MakeSolid(feature, lookup);
    if (!solid.ok()) return solid.status().WithContext(path);
    report.volume += solid->Volume();
    parts.push_back(&feature);
    solids.push_back(std::move(solid).value());
  }
  if (parts.empty())
    return Status::InvalidArgument(path + ": the model has no feature to export (" +
                                   std::to_string(report.consumed) + " inside Booleans)");
  report.exported = parts.size();
  if (format == ModelFileFormat::kStep) {
    ASBUILT_RETURN_IF_ERROR(WriteStepAssembly(parts, solids, options.model_name, path));
    std::error_code error;
    report.bytes = std::filesystem::file_size(path, error);
    return report;
  }
  ASBUILT_RETURN_IF_ERROR(WriteMesh(parts, solids, path, format, options, report));
  return report;
}

Result<TriangleMesh> ReadStepMesh(const std::string& path, double chordal_tolerance,
                                  double angular_tolerance, std::size_t* solid_count) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<StepSolid> solids, ReadStepSolids(path));
  if (solids.empty()) return Status::BadInput(path + ": the STEP file holds no solid");
  if (solid_count != nullptr) *solid_count = solids.size();
  TriangleMesh all;
  for (std::size_t i = 0; i < solids.size(); ++i) {
    auto mesh = solids[i].solid.Tessellate(chordal_tolerance, angular_tolerance);
    if (!mesh.ok())
      return mesh.status().WithContext(path + ": solid " + std::to_string(i) + " '" +
                                       solids[i].name + "'");
    all.Append(*mesh);
  }
  return all;
}

}  // namespace asbuilt
