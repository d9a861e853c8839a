#include "algorithms/update/mesh_validity_json.hpp"

#include <string>

namespace asbuilt {

nlohmann::json MeshValidityJson(const MeshValidityReport& report) {
  nlohmann::json pathologies = nlohmann::json::object();
  nlohmann::json failed = nlohmann::json::array();
  for (const PathologyFinding& f : report.findings) {
    nlohmann::json examples = nlohmann::json::array();
    for (const MeshExample& e : f.examples)
      examples.push_back(
          {{"vertices", e.vertices}, {"triangles", e.triangles}, {"position", e.position}});
    nlohmann::json entry = {{"name", std::string(MeshPathologyName(f.pathology))},
                            {"count", f.count},
                            {"examples", std::move(examples)}};
    if (f.pathology == MeshPathology::kGaps) entry["loops"] = f.loops;
    pathologies[std::string(MeshPathologyKey(f.pathology))] = std::move(entry);
    if (f.count > 0) failed.push_back(std::string(MeshPathologyName(f.pathology)));
  }
  return {{"valid", report.Valid()},       {"vertices", report.vertices},
          {"triangles", report.triangles}, {"edges", report.edges},
          {"shells", report.shells},       {"signed_volume", report.signed_volume},
          {"failed", std::move(failed)},   {"pathologies", std::move(pathologies)}};
}

}  // namespace asbuilt
