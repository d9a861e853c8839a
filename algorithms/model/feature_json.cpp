#include "algorithms/model/feature_json.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <set>
#include <string>

namespace asbuilt {
namespace {

using nlohmann::json;

constexpr double kDegree = std::numbers::pi / 180;
constexpr std::array<const char*, 3> kFlangeKinds = {"weld-neck", "slip-on", "blind"};
constexpr std::array<const char*, 5> kSectionKinds = {"h", "channel", "angle", "bar", "round-bar"};
constexpr std::array<const char*, 3> kBooleanOps = {"union", "difference", "intersection"};

json Point(const Vec3& v) {
  return json::array({v[0], v[1], v[2]});
}

// The parameters of each type, by name, into `j`.
struct GeometryJson {
  json& j;
  void operator()(const PipeFeature& g) const {
    j["start"] = Point(g.start);
    j["end"] = Point(g.end);
    j["outer_diameter"] = g.outer_diameter;
    j["wall_thickness"] = g.wall_thickness;
  }
  void operator()(const ElbowFeature& g) const {
    j["centre"] = Point(g.centre);
    j["normal"] = Point(g.normal);
    j["start_dir"] = Point(g.start_dir);
    j["bend_radius"] = g.bend_radius;
    j["angle_deg"] = g.angle / kDegree;
    j["outer_diameter"] = g.outer_diameter;
  }
  void operator()(const TeeFeature& g) const {
    j["run_start"] = Point(g.run_start);
    j["run_end"] = Point(g.run_end);
    j["branch_origin"] = Point(g.branch_origin);
    j["branch_end"] = Point(g.branch_end);
    j["run_diameter"] = g.run_diameter;
    j["branch_diameter"] = g.branch_diameter;
  }
  void operator()(const ReducerFeature& g) const {
    j["start"] = Point(g.start);
    j["end"] = Point(g.end);
    j["start_diameter"] = g.start_diameter;
    j["end_diameter"] = g.end_diameter;
    j["offset_dir"] = Point(g.offset_dir);
    j["eccentric_offset"] = g.eccentric_offset;
  }
  void operator()(const CapFeature& g) const {
    j["base"] = Point(g.base);
    j["direction"] = Point(g.direction);
    j["outer_diameter"] = g.outer_diameter;
    j["height"] = g.height;
  }
  void operator()(const FlangeFeature& g) const {
    j["face"] = Point(g.face);
    j["direction"] = Point(g.direction);
    j["kind"] = kFlangeKinds.at(static_cast<std::size_t>(g.kind));
    j["outer_diameter"] = g.outer_diameter;
    j["thickness"] = g.thickness;
    j["bore_diameter"] = g.bore_diameter;
    j["hub_diameter"] = g.hub_diameter;
    j["hub_length"] = g.hub_length;
  }
  void operator()(const SteelFeature& g) const {
    j["start"] = Point(g.start);
    j["end"] = Point(g.end);
    j["up"] = Point(g.up);
    j["kind"] = std::string(SectionKindName(g.kind));
    j["depth"] = g.depth;
    j["width"] = g.width;
    j["web_thickness"] = g.web_thickness;
    j["flange_thickness"] = g.flange_thickness;
  }
  void operator()(const BallFeature& g) const {
    j["centre"] = Point(g.centre);
    j["radius"] = g.radius;
  }
  void operator()(const PrismFeature& g) const {
    j["origin"] = Point(g.origin);
    j["normal"] = Point(g.normal);
    j["u_axis"] = Point(g.u_axis);
    json polygon = json::array();
    for (const auto& p : g.polygon)
      polygon.push_back(json::array({p[0], p[1]}));
    j["polygon"] = std::move(polygon);
    j["thickness"] = g.thickness;
  }
  void operator()(const BoxFeature& g) const {
    j["centre"] = Point(g.centre);
    j["x_axis"] = Point(g.x_axis);
    j["y_axis"] = Point(g.y_axis);
    j["size"] = Point(g.size);
  }
  void operator()(const BooleanFeature& g) const {
    j["op"] = kBooleanOps.at(static_cast<std::size_t>(g.op));
    j["operands"] = g.operands;
  }
};

// Reads the named fields of one object, keeping the first error, and at the end refuses the
// fields nobody asked for (a misspelt parameter must not pass silently).
class Fields {
 public:
  Fields(const json& j, std::string what) : j_(j), what_(std::move(what)) {}

  const json* Get(const char* name, bool required) {
    used_.insert(name);
    const auto it = j_.find(name);
    if (it == j_.end()) {
      if (required) Fail(name, "is missing");
      return nullptr;
    }
    return &*it;
  }
  double Number(const char* name, double fallback = 0, bool required = true) {
    const json* v = Get(name, required);
    if (!v) return fallback;
    if (!v->is_number() || !std::isfinite(v->get<double>())) {
      Fail(name, "must be a finite number");
      return fallback;
    }
    return v->get<double>();
  }
  double Optional(const char* name, double fallback) { return Number(name, fallback, false); }
  Vec3 Point(const char* name, const Vec3& fallback = {}, bool required = true) {
    const json* v = Get(name, required);
    if (!v) return fallback;
    if (!v->is_array() || v->size() != 3 || !(*v)[0].is_number() || !(*v)[1].is_number() ||
        !(*v)[2].is_number()) {
      Fail(name, "must be an array of 3 numbers");
      return fallback;
    }
    return {(*v)[0].get<double>(), (*v)[1].get<double>(), (*v)[2].get<double>()};
  }
  Vec3 OptionalPoint(const char* name, const Vec3& fallback) {
    return Point(name, fallback, false);
  }
  template <std::size_t N>
  std::size_t Word(const char* name, const std::array<const char*, N>& words, std::size_t fallback,
                   bool required) {
    const json* v = Get(name, required);
    if (!v) return fallback;
    if (v->is_string())
      for (std::size_t i = 0; i < N; ++i)
        if (v->get<std::string>() == words[i]) return i;
    std::string allowed;
    for (const char* w : words)
      allowed += std::string(allowed.empty() ? "" : ", ") + w;
    Fail(name, "must be one of " + allowed);
    return fallback;
  }
  std::uint64_t Unsigned(const char* name, std::uint64_t fallback = 0, bool required = false) {
    const json* v = Get(name, required);
    if (!v) return fallback;
    if (!v->is_number_unsigned()) {
      Fail(name, "must be a non-negative integer");
      return fallback;
    }
    return v->get<std::uint64_t>();
  }
  std::uint32_t Unsigned32(const char* name, bool required = false) {
    const std::uint64_t v = Unsigned(name, 0, required);
    if (v > UINT32_MAX) Fail(name, "must be below 2^32");
    return static_cast<std::uint32_t>(v);
  }
  std::string Text(const char* name) {
    const json* v = Get(name, false);
    if (!v) return {};
    if (!v->is_string()) Fail(name, "must be a string");
    return v->is_string() ? v->get<std::string>() : std::string();
  }
  void Fail(const std::string& name, const std::string& problem) {
    if (error_.ok()) error_ = Status::BadInput(what_ + ": field '" + name + "' " + problem);
  }
  Status Finish() {
    if (!j_.is_object()) return Status::BadInput(what_ + ": must be a JSON object");
    for (auto it = j_.begin(); it != j_.end() && error_.ok(); ++it)
      if (!used_.contains(it.key())) Fail(it.key(), "is not a parameter of it");
    return error_;
  }
  bool ok() const { return error_.ok(); }

 private:
  const json& j_;
  std::string what_;
  std::set<std::string> used_;
  Status error_;
};

std::vector<std::array<double, 2>> ReadPolygon(Fields& f) {
  std::vector<std::array<double, 2>> polygon;
  const json* v = f.Get("polygon", true);
  if (!v) return polygon;
  if (!v->is_array()) f.Fail("polygon", "must be an array of [u, v] pairs");
  for (std::size_t i = 0; v->is_array() && i < v->size(); ++i) {
    const json& p = (*v)[i];
    if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number()) {
      f.Fail("polygon", "vertex " + std::to_string(i) + " must be [u, v]");
      break;
    }
    polygon.push_back({p[0].get<double>(), p[1].get<double>()});
  }
  return polygon;
}

std::vector<std::uint64_t> ReadOperands(Fields& f) {
  std::vector<std::uint64_t> operands;
  const json* v = f.Get("operands", true);
  if (!v) return operands;
  for (std::size_t i = 0; v->is_array() && i < v->size(); ++i) {
    if (!(*v)[i].is_number_unsigned()) break;
    operands.push_back((*v)[i].get<std::uint64_t>());
  }
  if (!v->is_array() || operands.size() != v->size())
    f.Fail("operands", "must be an array of feature ids");
  return operands;
}

Result<FeatureGeometry> ReadGeometry(const std::string& type, Fields& f) {
  if (type == "pipe")
    return FeatureGeometry(PipeFeature{f.Point("start"), f.Point("end"), f.Number("outer_diameter"),
                                       f.Optional("wall_thickness", 0)});
  if (type == "elbow")
    return FeatureGeometry(ElbowFeature{f.Point("centre"), f.Point("normal"), f.Point("start_dir"),
                                        f.Number("bend_radius"), f.Number("angle_deg") * kDegree,
                                        f.Number("outer_diameter")});
  if (type == "tee")
    return FeatureGeometry(TeeFeature{f.Point("run_start"), f.Point("run_end"),
                                      f.Point("branch_origin"), f.Point("branch_end"),
                                      f.Number("run_diameter"), f.Number("branch_diameter")});
  if (type == "reducer")
    return FeatureGeometry(ReducerFeature{
        f.Point("start"), f.Point("end"), f.Number("start_diameter"), f.Number("end_diameter"),
        f.OptionalPoint("offset_dir", {0, 0, 0}), f.Optional("eccentric_offset", 0)});
  if (type == "cap")
    return FeatureGeometry(CapFeature{f.Point("base"), f.Point("direction"),
                                      f.Number("outer_diameter"), f.Number("height")});
  if (type == "flange")
    return FeatureGeometry(FlangeFeature{
        f.Point("face"), f.Point("direction"),
        static_cast<FlangeKind>(f.Word("kind", kFlangeKinds, 1, true)), f.Number("outer_diameter"),
        f.Number("thickness"), f.Optional("bore_diameter", 0), f.Optional("hub_diameter", 0),
        f.Optional("hub_length", 0)});
  if (type == "steel")
    return FeatureGeometry(SteelFeature{
        f.Point("start"), f.Point("end"), f.Point("up"),
        static_cast<SectionKind>(f.Word("kind", kSectionKinds, 0, true)), f.Number("depth"),
        f.Number("width"), f.Optional("web_thickness", 0), f.Optional("flange_thickness", 0)});
  if (type == "ball") return FeatureGeometry(BallFeature{f.Point("centre"), f.Number("radius")});
  if (type == "prism")
    return FeatureGeometry(PrismFeature{f.Point("origin"), f.Point("normal"), f.Point("u_axis"),
                                        ReadPolygon(f), f.Number("thickness")});
  if (type == "box")
    return FeatureGeometry(BoxFeature{f.Point("centre"), f.OptionalPoint("x_axis", {1, 0, 0}),
                                      f.OptionalPoint("y_axis", {0, 1, 0}), f.Point("size")});
  if (type == "boolean")
    return FeatureGeometry(BooleanFeature{
        static_cast<BooleanOp>(f.Word("op", kBooleanOps, 0, true)), ReadOperands(f)});
  return Status::BadInput("feature: field 'type' names no feature type: '" + type +
                          "' (pipe, elbow, tee, reducer, cap, flange, steel, ball, prism, box, "
                          "boolean)");
}

void ReadStandard(Fields& f, StandardDesignation& standard) {
  const json* v = f.Get("standard", false);
  if (!v) return;
  Fields inner(*v, "standard");
  standard = {inner.Text("standard"), inner.Text("size"), inner.Text("schedule")};
  if (const Status s = inner.Finish(); !s.ok()) f.Fail("standard", s.message());
}

template <typename T, typename Fn>
std::vector<T> ReadList(Fields& f, const char* name, Fn&& read) {
  std::vector<T> out;
  const json* v = f.Get(name, false);
  if (!v) return out;
  if (!v->is_array()) f.Fail(name, "must be an array");
  for (std::size_t i = 0; v->is_array() && i < v->size(); ++i) {
    Fields inner((*v)[i], std::string(name) + "[" + std::to_string(i) + "]");
    out.push_back(read(inner));
    if (const Status s = inner.Finish(); !s.ok()) {
      f.Fail(name, s.message());
      break;
    }
  }
  return out;
}

}  // namespace

json FeatureJson(const Feature& feature) {
  json j;
  j["id"] = feature.id;
  j["type"] = std::string(FeatureTypeName(feature.geometry));
  j["name"] = feature.name;
  std::visit(GeometryJson{j}, feature.geometry);
  j["standard"] = {{"standard", feature.standard.standard},
                   {"size", feature.standard.size},
                   {"schedule", feature.standard.schedule}};
  j["sources"] = json::array();
  for (const FeatureSource& s : feature.sources)
    j["sources"].push_back(
        {{"scan_id", s.scan_id}, {"primitive_label", s.primitive_label}, {"points", s.points}});
  j["connections"] = json::array();
  for (const Connection& c : feature.connections)
    j["connections"].push_back(
        {{"port", c.port}, {"other", c.other}, {"other_port", c.other_port}});
  j["consumed_by"] = feature.consumed_by;
  return j;
}

json ModelJson(const FeatureModel& model) {
  json features = json::array();
  for (const Feature& f : model.features)
    features.push_back(FeatureJson(f));
  return {{"version", model.version},
          {"frame", "world"},
          {"units", "m"},
          {"features", std::move(features)}};
}

json VersionJson(const ModelVersion& v) {
  return {{"version", v.id},
          {"parent", v.parent},
          {"description", v.description},
          {"time_unix_ms", v.time_unix_ms},
          {"added", v.added},
          {"replaced", v.replaced},
          {"removed", v.removed}};
}

Result<Feature> FeatureFromJson(const json& j) {
  if (!j.is_object()) return Status::BadInput("feature: must be a JSON object");
  const auto type = j.find("type");
  if (type == j.end() || !type->is_string())
    return Status::BadInput("feature: field 'type' is missing or not a string");
  Fields f(j, type->get<std::string>());
  f.Get("type", true);
  Feature feature;
  ASBUILT_ASSIGN_OR_RETURN(feature.geometry, ReadGeometry(type->get<std::string>(), f));
  feature.id = f.Unsigned("id");
  feature.name = f.Text("name");
  ReadStandard(f, feature.standard);
  feature.sources = ReadList<FeatureSource>(f, "sources", [](Fields& s) {
    return FeatureSource{s.Unsigned32("scan_id", true), s.Unsigned32("primitive_label"),
                         s.Unsigned("points")};
  });
  feature.connections = ReadList<Connection>(f, "connections", [](Fields& c) {
    return Connection{c.Unsigned32("port", true), c.Unsigned("other", 0, true),
                      c.Unsigned32("other_port", true)};
  });
  feature.consumed_by = f.Unsigned("consumed_by");
  ASBUILT_RETURN_IF_ERROR(f.Finish());
  return feature;
}

}  // namespace asbuilt
