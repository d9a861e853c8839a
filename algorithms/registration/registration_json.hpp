// JSON of registration's intermediate results, as `asbuilt planes` and `asbuilt lines` write them:
// planes and lines with their indices (the numbers a match file of lines refers to, seed 001
// §4.3.2), and reading them back.
//
// Owns the layout: a plane {"index", "normal": [x,y,z], "offset", "centroid", "points", "rms",
// "mean_confidence", "bbox": [xmin,ymin,zmin,xmax,ymax,zmax]} (normal·p + offset = 0); a line
// {"index", "plane_a", "plane_b", "point" (nearest the origin), "direction", "start", "end",
// "length", "angle_degrees"}; a document {"frame", "source", "planes": [...], "lines": [...],
// "stats": {...}} where "lines" and "stats" may be absent. Its header carries nlohmann::json: for
// .cpp files of the CLI and of registration.
// Thread-safety: pure functions.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "algorithms/registration/registration_types.hpp"
#include "storage/status.hpp"

namespace asbuilt {

nlohmann::json PlaneJson(const SupportedPlane& plane, std::uint32_t index);
nlohmann::json LineJson(const PlaneLine& line, std::uint32_t index);
nlohmann::json PlanesJson(const std::vector<SupportedPlane>& planes);
nlohmann::json LinesJson(const std::vector<PlaneLine>& lines);

// The planes (or lines) of a document's "planes" ("lines") array, in index order. kBadInput naming
// the entry and field that is missing or malformed, or an index out of order.
Result<std::vector<SupportedPlane>> PlanesFromJson(const nlohmann::json& document);
Result<std::vector<PlaneLine>> LinesFromJson(const nlohmann::json& document);

}  // namespace asbuilt
