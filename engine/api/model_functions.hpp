// ModelFunctions: what the query server needs from the algorithms layer to serve the feature
// model (storage/model_store.hpp) — its JSON documents, parsing an edit, and a feature's mesh.
//
// Owns: the plain interface between engine/api and algorithms/model. The server reads and writes
// the model through the store itself; the JSON of features (algorithms/model/feature_json.hpp)
// and solids (algorithms/model/solids/) sit above the engine, so the tools layer fills this
// struct (tools/cli/model_api.cpp) as it passes the visitor and job tables. Documents travel as
// JSON text, the same documents `asbuilt model ... --json` prints. An empty function: the server
// answers that call `unsupported`.
// Thread-safety: every function is called from worker threads, several at once; they must be
// pure (or thread-safe).
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "storage/feature.hpp"
#include "storage/model_store.hpp"
#include "storage/model_validation.hpp"
#include "storage/status.hpp"

namespace asbuilt::api {

// One feature's tessellation in the world frame, for viewers: float x y z per vertex, three
// indices per triangle (counter-clockwise seen from outside), and the exact solid's volume.
struct FeatureMeshData {
  std::uint64_t id = 0;
  std::vector<float> vertices;
  std::vector<std::uint32_t> triangles;
  double solid_volume = 0;  // m³, of the B-rep the mesh approximates
};

struct ModelFunctions {
  // The model document: what `asbuilt model A list --json` prints for `model` and `missing`.
  std::function<std::string(const FeatureModel& model,
                            const std::vector<MissingScanSource>& missing)>
      model_json;
  // What `asbuilt model A history --json` prints.
  std::function<std::string(const ModelHead& head, const std::vector<ModelVersion>& versions)>
      history_json;
  // One version as a JSON object (VersionJson).
  std::function<std::string(const ModelVersion& version)> version_json;
  // An edit document {"description", "added": [features], "replaced": [features], "removed":
  // [ids]} against the head: added features with id 0 get ids from head.next_feature_id up.
  // kBadInput naming the field for a malformed document.
  std::function<Result<ModelEdit>(std::string_view json, const ModelHead& head)> edit_from_json;
  // The mesh of `feature`'s solid at `chordal_tolerance` (metres); `model` holds a Boolean's
  // operands.
  std::function<Result<FeatureMeshData>(const Feature& feature, std::span<const Feature> model,
                                        double chordal_tolerance)>
      mesh;
};

}  // namespace asbuilt::api
