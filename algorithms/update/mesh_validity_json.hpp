// MeshValidityJson: the validity report as JSON (what `asbuilt check-solid --json` prints):
// {"valid", "vertices", "triangles", "edges", "shells", "signed_volume", "failed": [names],
//  "pathologies": {key: {"name", "count", ["loops",] "examples": [{"vertices", "triangles",
//  "position"}]}}}, every pathology present (count 0 when absent), in Fig 3.3's order.
// Thread-safety: pure function.
#pragma once

#include <nlohmann/json.hpp>

#include "algorithms/update/mesh_validity.hpp"

namespace asbuilt {

nlohmann::json MeshValidityJson(const MeshValidityReport& report);

}  // namespace asbuilt
