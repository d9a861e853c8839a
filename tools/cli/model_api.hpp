// AlgorithmModelFunctions: the feature model's JSON (algorithms/model/feature_json.hpp) and
// solids (algorithms/model/solids/) as the query server's ModelFunctions
// (engine/api/model_functions.hpp), which `asbuilt serve` passes to RunServer.
// Owns: the edit document's format on the server ({"description", "added", "replaced",
// "removed"}) and a feature's mesh for viewers.
// Thread-safety: the functions are pure; solids may be made on several threads at once.
#pragma once

#include "engine/api/model_functions.hpp"

namespace asbuilt::cli {

api::ModelFunctions AlgorithmModelFunctions();

}  // namespace asbuilt::cli
