// JSON of features and models (`asbuilt model ... --json`, `model add --json FILE`): world
// frame, metres; every parameter by its storage/feature.hpp name, angles in degrees
// (`angle_deg`). A feature is one flat object:
//   {"id": 12, "type": "pipe", "name": "line 3", "start": [x, y, z], "end": [x, y, z],
//    "outer_diameter": 0.219, "wall_thickness": 0,
//    "standard": {"standard": "ASME B36.10M", "size": "NPS 8", "schedule": "STD"},
//    "sources": [{"scan_id": 0, "primitive_label": 3, "points": 5120}],
//    "connections": [{"port": 1, "other": 13, "other_port": 0}], "consumed_by": 0}
// Enumerations are words: flange "kind" weld-neck | slip-on | blind; steel "kind" h | channel |
// angle | bar; boolean "op" union | difference | intersection; a prism's "polygon" is [[u, v],
// ...]. A model is {"version", "frame": "world", "units": "m", "features": [...]}.
// Parsing (FeatureFromJson) needs "type" and the type's defining parameters; optional ones
// default as in feature.hpp (a pipe's wall_thickness, a reducer's offset, a flange's hub, ...),
// as do id (0: the caller assigns one), name, standard, sources, connections, consumed_by. An
// unknown field, a missing one or one of the wrong kind is kBadInput naming the field.
// Its header carries nlohmann::json: for the CLI's and the jobs' .cpp files.
// Thread-safety: pure functions.
#pragma once

#include <nlohmann/json.hpp>

#include "storage/feature.hpp"
#include "storage/model_store.hpp"

namespace asbuilt {

nlohmann::json FeatureJson(const Feature& feature);
nlohmann::json ModelJson(const FeatureModel& model);
nlohmann::json VersionJson(const ModelVersion& version);
Result<Feature> FeatureFromJson(const nlohmann::json& j);

}  // namespace asbuilt
