#include "algorithms/registration/registration_json.hpp"

#include <cmath>

namespace asbuilt {
namespace {

nlohmann::json Vec(const Vec3& v) {
  return nlohmann::json::array({v[0], v[1], v[2]});
}

Status Missing(const char* kind, std::size_t i, const char* field) {
  return Status::BadInput(std::string(kind) + " " + std::to_string(i) + ": field '" + field +
                          "' is missing or not what it should be");
}

bool ReadVec(const nlohmann::json& j, const char* field, Vec3& out) {
  const auto it = j.find(field);
  if (it == j.end() || !it->is_array() || it->size() != 3) return false;
  for (int c = 0; c < 3; ++c) {
    if (!(*it)[c].is_number()) return false;
    out[c] = (*it)[c].get<double>();
  }
  return true;
}

bool ReadNumber(const nlohmann::json& j, const char* field, double& out) {
  const auto it = j.find(field);
  if (it == j.end() || !it->is_number()) return false;
  out = it->get<double>();
  return true;
}

// The document's array `field`, each entry an object whose "index" is its position.
Result<const nlohmann::json*> Entries(const nlohmann::json& document, const char* field,
                                      const char* kind) {
  if (!document.is_object() || !document.contains(field) || !document[field].is_array())
    return Status::BadInput(std::string("the document has no '") + field + "' array");
  const nlohmann::json& array = document[field];
  for (std::size_t i = 0; i < array.size(); ++i) {
    const auto& e = array[i];
    if (!e.is_object() || !e.contains("index") || !e["index"].is_number_unsigned() ||
        e["index"].get<std::uint64_t>() != i)
      return Status::BadInput(std::string(kind) + " at position " + std::to_string(i) +
                              " must be an object with \"index\": " + std::to_string(i));
  }
  return &array;
}

}  // namespace

nlohmann::json PlaneJson(const SupportedPlane& p, std::uint32_t index) {
  return {{"index", index},
          {"normal", Vec(p.normal)},
          {"offset", p.offset},
          {"centroid", Vec(p.centroid)},
          {"points", p.points},
          {"rms", p.rms},
          {"mean_confidence", p.mean_confidence},
          {"bbox", nlohmann::json(p.bbox)}};
}

nlohmann::json LineJson(const PlaneLine& l, std::uint32_t index) {
  const double length = std::sqrt((l.end[0] - l.start[0]) * (l.end[0] - l.start[0]) +
                                  (l.end[1] - l.start[1]) * (l.end[1] - l.start[1]) +
                                  (l.end[2] - l.start[2]) * (l.end[2] - l.start[2]));
  return {{"index", index},
          {"plane_a", l.plane_a},
          {"plane_b", l.plane_b},
          {"point", Vec(l.point)},
          {"direction", Vec(l.direction)},
          {"start", Vec(l.start)},
          {"end", Vec(l.end)},
          {"length", length},
          {"angle_degrees", l.angle_degrees}};
}

nlohmann::json PlanesJson(const std::vector<SupportedPlane>& planes) {
  nlohmann::json array = nlohmann::json::array();
  for (std::size_t i = 0; i < planes.size(); ++i)
    array.push_back(PlaneJson(planes[i], static_cast<std::uint32_t>(i)));
  return array;
}

nlohmann::json LinesJson(const std::vector<PlaneLine>& lines) {
  nlohmann::json array = nlohmann::json::array();
  for (std::size_t i = 0; i < lines.size(); ++i)
    array.push_back(LineJson(lines[i], static_cast<std::uint32_t>(i)));
  return array;
}

Result<std::vector<SupportedPlane>> PlanesFromJson(const nlohmann::json& document) {
  ASBUILT_ASSIGN_OR_RETURN(const nlohmann::json* array, Entries(document, "planes", "plane"));
  std::vector<SupportedPlane> planes;
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto& e = (*array)[i];
    SupportedPlane p;
    if (!ReadVec(e, "normal", p.normal)) return Missing("plane", i, "normal");
    if (!ReadNumber(e, "offset", p.offset)) return Missing("plane", i, "offset");
    if (!ReadVec(e, "centroid", p.centroid)) return Missing("plane", i, "centroid");
    if (!e.contains("points") || !e["points"].is_number_unsigned())
      return Missing("plane", i, "points");
    p.points = e["points"].get<std::uint64_t>();
    if (!ReadNumber(e, "rms", p.rms)) return Missing("plane", i, "rms");
    if (!ReadNumber(e, "mean_confidence", p.mean_confidence))
      return Missing("plane", i, "mean_confidence");
    const auto box = e.find("bbox");
    if (box == e.end() || !box->is_array() || box->size() != 6) return Missing("plane", i, "bbox");
    for (int c = 0; c < 6; ++c) {
      if (!(*box)[c].is_number()) return Missing("plane", i, "bbox");
      p.bbox[c] = (*box)[c].get<double>();
    }
    const double n = std::sqrt(p.normal[0] * p.normal[0] + p.normal[1] * p.normal[1] +
                               p.normal[2] * p.normal[2]);
    if (std::abs(n - 1) > 1e-6)
      return Status::BadInput("plane " + std::to_string(i) + ": the normal is not a unit vector");
    planes.push_back(p);
  }
  return planes;
}

Result<std::vector<PlaneLine>> LinesFromJson(const nlohmann::json& document) {
  ASBUILT_ASSIGN_OR_RETURN(const nlohmann::json* array, Entries(document, "lines", "line"));
  std::vector<PlaneLine> lines;
  for (std::size_t i = 0; i < array->size(); ++i) {
    const auto& e = (*array)[i];
    PlaneLine l;
    for (const char* f : {"plane_a", "plane_b"})
      if (!e.contains(f) || !e[f].is_number_unsigned()) return Missing("line", i, f);
    l.plane_a = e["plane_a"].get<std::uint32_t>();
    l.plane_b = e["plane_b"].get<std::uint32_t>();
    if (!ReadVec(e, "point", l.point)) return Missing("line", i, "point");
    if (!ReadVec(e, "direction", l.direction)) return Missing("line", i, "direction");
    if (!ReadVec(e, "start", l.start)) return Missing("line", i, "start");
    if (!ReadVec(e, "end", l.end)) return Missing("line", i, "end");
    if (!ReadNumber(e, "angle_degrees", l.angle_degrees))
      return Missing("line", i, "angle_degrees");
    const double n = std::sqrt(l.direction[0] * l.direction[0] + l.direction[1] * l.direction[1] +
                               l.direction[2] * l.direction[2]);
    if (std::abs(n - 1) > 1e-6)
      return Status::BadInput("line " + std::to_string(i) + ": the direction is not a unit vector");
    lines.push_back(l);
  }
  return lines;
}

}  // namespace asbuilt
