#include "tools/cli/model_api.hpp"

#include <nlohmann/json.hpp>
#include <set>

#include "algorithms/model/feature_edit.hpp"
#include "algorithms/model/feature_json.hpp"
#include "algorithms/model/solids/solid.hpp"

namespace asbuilt::cli {
namespace {

std::string ModelDocument(const FeatureModel& model,
                          const std::vector<MissingScanSource>& missing) {
  nlohmann::json j = ModelJson(model);
  j["missing_scans"] = nlohmann::json::array();
  for (const MissingScanSource& m : missing)
    j["missing_scans"].push_back({{"feature", m.feature_id}, {"scan", m.scan_id}});
  return j.dump();
}

std::string HistoryDocument(const ModelHead& head, const std::vector<ModelVersion>& versions) {
  nlohmann::json list = nlohmann::json::array();
  for (const ModelVersion& v : versions) {
    list.push_back(VersionJson(v));
    list.back()["undone"] = v.id > head.head;
  }
  return nlohmann::json{{"head", head.head}, {"versions", std::move(list)}}.dump();
}

Result<std::vector<Feature>> FeatureList(const nlohmann::json& j, const char* field) {
  std::vector<Feature> features;
  if (!j.contains(field)) return features;
  if (!j[field].is_array()) return Status::BadInput(std::string(field) + ": not an array");
  for (std::size_t i = 0; i < j[field].size(); ++i) {
    auto f = FeatureFromJson(j[field][i]);
    if (!f.ok()) return f.status().WithContext(std::string(field) + "[" + std::to_string(i) + "]");
    features.push_back(std::move(f).value());
  }
  return features;
}

Result<ModelEdit> EditFromJson(std::string_view text, const ModelHead& head) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded()) return Status::BadInput("the edit is not valid JSON");
  if (!j.is_object()) return Status::BadInput("the edit is not a JSON object");
  for (const auto& [key, value] : j.items())
    if (key != "description" && key != "added" && key != "replaced" && key != "removed")
      return Status::BadInput("the edit has an unknown field '" + key +
                              "' (description, added, replaced, removed)");
  ModelEdit edit;
  if (j.contains("description")) {
    if (!j["description"].is_string()) return Status::BadInput("description: not a string");
    edit.description = j["description"].get<std::string>();
  }
  ASBUILT_ASSIGN_OR_RETURN(edit.added, FeatureList(j, "added"));
  ASBUILT_ASSIGN_OR_RETURN(edit.replaced, FeatureList(j, "replaced"));
  if (j.contains("removed")) {
    if (!j["removed"].is_array()) return Status::BadInput("removed: not an array of ids");
    for (const auto& id : j["removed"]) {
      if (!id.is_number_unsigned()) return Status::BadInput("removed: not an array of ids");
      edit.removed.push_back(id.get<std::uint64_t>());
    }
  }
  AssignIds(edit.added, head.next_feature_id);
  if (edit.description.empty())
    edit.description = "edit: " + std::to_string(edit.added.size()) + " added, " +
                       std::to_string(edit.replaced.size()) + " replaced, " +
                       std::to_string(edit.removed.size()) + " removed";
  return edit;
}

Result<api::FeatureMeshData> MeshFeature(const Feature& feature, std::span<const Feature> model,
                                         double chordal_tolerance) {
  ASBUILT_ASSIGN_OR_RETURN(const Solid solid, MakeSolid(feature, model));
  auto mesh = solid.Tessellate(chordal_tolerance);
  if (!mesh.ok()) return mesh.status().WithContext(DescribeFeature(feature));
  api::FeatureMeshData out;
  out.id = feature.id;
  out.solid_volume = solid.Volume();
  out.vertices.reserve(mesh->vertices.size() * 3);
  for (const Vec3& v : mesh->vertices)
    for (const double c : v)
      out.vertices.push_back(static_cast<float>(c));
  out.triangles.reserve(mesh->triangles.size() * 3);
  for (const auto& t : mesh->triangles)
    out.triangles.insert(out.triangles.end(), t.begin(), t.end());
  return out;
}

}  // namespace

api::ModelFunctions AlgorithmModelFunctions() {
  api::ModelFunctions functions;
  functions.model_json = ModelDocument;
  functions.history_json = HistoryDocument;
  functions.version_json = [](const ModelVersion& v) { return VersionJson(v).dump(); };
  functions.edit_from_json = EditFromJson;
  functions.mesh = MeshFeature;
  return functions;
}

}  // namespace asbuilt::cli
