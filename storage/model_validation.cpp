#include "storage/model_validation.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>
#include <string>
#include <unordered_map>

#include "storage/feature_codec.hpp"

namespace asbuilt {
namespace {

constexpr double kUnitTolerance = 1e-6;

double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

std::string Text(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.9g", v);
  return buffer;
}

// Checks parameters in order and keeps the first failure, named by the parameter.
class ParameterCheck {
 public:
  void Finite(const char* name, double v) {
    if (ok() && !std::isfinite(v)) error_ = std::string(name) + " is not a finite number";
  }
  void Point(const char* name, const Vec3& v) {
    for (const double c : v)
      Finite(name, c);
  }
  void Positive(const char* name, double v) {
    Finite(name, v);
    if (ok() && !(v > 0)) error_ = std::string(name) + " must be > 0, is " + Text(v);
  }
  void NonNegative(const char* name, double v) {
    Finite(name, v);
    if (ok() && v < 0) error_ = std::string(name) + " must be ≥ 0, is " + Text(v);
  }
  void Unit(const char* name, const Vec3& v) {
    Point(name, v);
    const double length = std::sqrt(Dot(v, v));
    if (ok() && std::abs(length - 1) > kUnitTolerance)
      error_ = std::string(name) + " must be a unit vector, has length " + Text(length);
  }
  void Perpendicular(const char* a, const Vec3& u, const char* b, const Vec3& v) {
    if (ok() && std::abs(Dot(u, v)) > kUnitTolerance)
      error_ =
          std::string(a) + " and " + b + " must be perpendicular (dot " + Text(Dot(u, v)) + ")";
  }
  void Distinct(const char* a, const Vec3& u, const char* b, const Vec3& v) {
    if (ok() && u == v) error_ = std::string(a) + " and " + b + " coincide";
  }
  void Fail(std::string message) {
    if (ok()) error_ = std::move(message);
  }
  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

 private:
  std::string error_;
};

struct GeometryCheck {
  ParameterCheck& c;
  void operator()(const PipeFeature& g) {
    c.Point("start", g.start);
    c.Point("end", g.end);
    c.Distinct("start", g.start, "end", g.end);
    c.Positive("outer_diameter", g.outer_diameter);
    c.NonNegative("wall_thickness", g.wall_thickness);
    if (c.ok() && g.wall_thickness >= g.outer_diameter / 2)
      c.Fail("wall_thickness " + Text(g.wall_thickness) + " must be under the radius " +
             Text(g.outer_diameter / 2));
  }
  void operator()(const ElbowFeature& g) {
    c.Point("centre", g.centre);
    c.Unit("normal", g.normal);
    c.Unit("start_dir", g.start_dir);
    c.Perpendicular("normal", g.normal, "start_dir", g.start_dir);
    c.Positive("bend_radius", g.bend_radius);
    c.Positive("angle", g.angle);
    if (c.ok() && g.angle > std::numbers::pi + 1e-12)
      c.Fail("angle must be at most π, is " + Text(g.angle));
    c.Positive("outer_diameter", g.outer_diameter);
  }
  void operator()(const TeeFeature& g) {
    c.Point("run_start", g.run_start);
    c.Point("run_end", g.run_end);
    c.Point("branch_origin", g.branch_origin);
    c.Point("branch_end", g.branch_end);
    c.Distinct("run_start", g.run_start, "run_end", g.run_end);
    c.Distinct("branch_origin", g.branch_origin, "branch_end", g.branch_end);
    c.Positive("run_diameter", g.run_diameter);
    c.Positive("branch_diameter", g.branch_diameter);
  }
  void operator()(const ReducerFeature& g) {
    c.Point("start", g.start);
    c.Point("end", g.end);
    c.Distinct("start", g.start, "end", g.end);
    c.Positive("start_diameter", g.start_diameter);
    c.Positive("end_diameter", g.end_diameter);
    c.NonNegative("eccentric_offset", g.eccentric_offset);
    if (g.eccentric_offset > 0) c.Unit("offset_dir", g.offset_dir);
    c.Point("offset_dir", g.offset_dir);
  }
  void operator()(const CapFeature& g) {
    c.Point("base", g.base);
    c.Unit("direction", g.direction);
    c.Positive("outer_diameter", g.outer_diameter);
    c.Positive("height", g.height);
  }
  void operator()(const FlangeFeature& g) {
    c.Point("face", g.face);
    c.Unit("direction", g.direction);
    c.Positive("outer_diameter", g.outer_diameter);
    c.Positive("thickness", g.thickness);
    c.NonNegative("bore_diameter", g.bore_diameter);
    c.NonNegative("hub_diameter", g.hub_diameter);
    c.NonNegative("hub_length", g.hub_length);
    if (c.ok() && g.kind != FlangeKind::kBlind && !(g.bore_diameter < g.outer_diameter))
      c.Fail("bore_diameter " + Text(g.bore_diameter) + " must be under outer_diameter " +
             Text(g.outer_diameter));
    if (g.kind == FlangeKind::kWeldNeck) {
      c.Positive("hub_diameter", g.hub_diameter);
      c.Positive("hub_length", g.hub_length);
    }
  }
  void operator()(const SteelFeature& g) {
    c.Point("start", g.start);
    c.Point("end", g.end);
    c.Distinct("start", g.start, "end", g.end);
    c.Unit("up", g.up);
    if (c.ok()) {
      const Vec3 axis{g.end[0] - g.start[0], g.end[1] - g.start[1], g.end[2] - g.start[2]};
      const double length = std::sqrt(Dot(axis, axis));
      if (std::abs(Dot(axis, g.up)) > kUnitTolerance * std::max(1.0, length))
        c.Fail("up must be perpendicular to the axis from start to end");
    }
    c.Positive("depth", g.depth);
    c.Positive("width", g.width);
    if (g.kind == SectionKind::kRoundBar && g.depth != g.width)
      c.Fail("a round bar's depth and width are its diameter: they must be equal");
    if (g.kind == SectionKind::kBar || g.kind == SectionKind::kRoundBar) {
      c.NonNegative("web_thickness", g.web_thickness);
      c.NonNegative("flange_thickness", g.flange_thickness);
    } else {
      c.Positive("web_thickness", g.web_thickness);
      c.Positive("flange_thickness", g.flange_thickness);
    }
  }
  void operator()(const BallFeature& g) {
    c.Point("centre", g.centre);
    c.Positive("radius", g.radius);
  }
  void operator()(const PrismFeature& g) {
    c.Point("origin", g.origin);
    c.Unit("normal", g.normal);
    c.Unit("u_axis", g.u_axis);
    c.Perpendicular("normal", g.normal, "u_axis", g.u_axis);
    if (c.ok() && g.polygon.size() < 3)
      c.Fail("polygon has " + std::to_string(g.polygon.size()) + " vertices, needs at least 3");
    if (c.ok() && g.polygon.size() > kMaxPrismVertices)
      c.Fail("polygon has " + std::to_string(g.polygon.size()) + " vertices, at most " +
             std::to_string(kMaxPrismVertices) + " allowed");
    for (const auto& p : g.polygon) {
      c.Finite("polygon", p[0]);
      c.Finite("polygon", p[1]);
    }
    c.Positive("thickness", g.thickness);
  }
  void operator()(const BoxFeature& g) {
    c.Point("centre", g.centre);
    c.Unit("x_axis", g.x_axis);
    c.Unit("y_axis", g.y_axis);
    c.Perpendicular("x_axis", g.x_axis, "y_axis", g.y_axis);
    for (const double s : g.size)
      c.Positive("size", s);
  }
  void operator()(const BooleanFeature& g) {
    if (static_cast<unsigned>(g.op) > static_cast<unsigned>(BooleanOp::kIntersection))
      c.Fail("op has the unknown value " + std::to_string(static_cast<unsigned>(g.op)));
    if (c.ok() && g.operands.size() < 2)
      c.Fail("a boolean needs at least 2 operands, has " + std::to_string(g.operands.size()));
    if (c.ok() && g.operands.size() > kMaxBooleanOperands)
      c.Fail("a boolean has " + std::to_string(g.operands.size()) + " operands, at most " +
             std::to_string(kMaxBooleanOperands) + " allowed");
    if (c.ok() && std::set(g.operands.begin(), g.operands.end()).size() != g.operands.size())
      c.Fail("operands name a feature twice");
  }
};

void CheckTexts(const Feature& f, ParameterCheck& c) {
  const std::pair<const char*, const std::string*> texts[] = {{"name", &f.name},
                                                              {"standard", &f.standard.standard},
                                                              {"standard size", &f.standard.size},
                                                              {"schedule", &f.standard.schedule}};
  for (const auto& [what, text] : texts)
    if (text->size() > kMaxFeatureText)
      c.Fail(std::string(what) + " has " + std::to_string(text->size()) + " bytes, at most " +
             std::to_string(kMaxFeatureText) + " allowed");
  if (f.sources.size() > kMaxFeatureSources)
    c.Fail("has " + std::to_string(f.sources.size()) + " sources, at most " +
           std::to_string(kMaxFeatureSources) + " allowed");
  if (f.connections.size() > kMaxFeatureConnections)
    c.Fail("has " + std::to_string(f.connections.size()) + " connections, at most " +
           std::to_string(kMaxFeatureConnections) + " allowed");
}

std::string Named(const Feature& f) {
  return "feature " + std::to_string(f.id) + " (" + std::string(FeatureTypeName(f.geometry)) + ")";
}

Status CheckConnections(const Feature& f,
                        const std::unordered_map<std::uint64_t, const Feature*>& by_id) {
  for (const Connection& c : f.connections) {
    const auto other = by_id.find(c.other);
    if (c.other == f.id) return Status::InvalidArgument(Named(f) + ": connection to itself");
    if (other == by_id.end())
      return Status::InvalidArgument(Named(f) + ": connection to feature " +
                                     std::to_string(c.other) + ", which does not exist");
    const Connection back{c.other_port, f.id, c.port};
    const auto& theirs = other->second->connections;
    if (std::find(theirs.begin(), theirs.end(), back) == theirs.end())
      return Status::InvalidArgument(
          Named(f) + ": port " + std::to_string(c.port) + " connects to " + Named(*other->second) +
          " port " + std::to_string(c.other_port) + ", which does not record the connection back");
  }
  return Status::Ok();
}

Status CheckConsumption(const Feature& f,
                        const std::unordered_map<std::uint64_t, const Feature*>& by_id) {
  if (const auto* boolean = std::get_if<BooleanFeature>(&f.geometry))
    for (const std::uint64_t operand : boolean->operands) {
      const auto it = by_id.find(operand);
      if (operand == f.id) return Status::InvalidArgument(Named(f) + ": operand is itself");
      if (it == by_id.end())
        return Status::InvalidArgument(Named(f) + ": operand " + std::to_string(operand) +
                                       " does not exist");
      if (it->second->consumed_by != f.id)
        return Status::InvalidArgument(
            Named(f) + ": operand " + Named(*it->second) +
            (it->second->consumed_by == 0
                 ? std::string(" is not marked consumed by it")
                 : " is already consumed by feature " + std::to_string(it->second->consumed_by)));
    }
  if (f.consumed_by == 0) return Status::Ok();
  const auto owner = by_id.find(f.consumed_by);
  const auto* boolean =
      owner == by_id.end() ? nullptr : std::get_if<BooleanFeature>(&owner->second->geometry);
  if (!boolean || std::find(boolean->operands.begin(), boolean->operands.end(), f.id) ==
                      boolean->operands.end())
    return Status::InvalidArgument(Named(f) + ": consumed by feature " +
                                   std::to_string(f.consumed_by) +
                                   ", which is no boolean that has it as an operand");
  return Status::Ok();
}

// Operands form trees: following consumed_by from any feature ends within n steps.
Status CheckNoCycle(const std::vector<Feature>& features,
                    const std::unordered_map<std::uint64_t, const Feature*>& by_id) {
  for (const Feature& f : features) {
    const Feature* at = &f;
    for (std::size_t steps = 0; at->consumed_by != 0; ++steps) {
      if (steps > features.size())
        return Status::InvalidArgument(Named(f) + ": booleans consume each other in a cycle");
      at = by_id.at(at->consumed_by);
    }
  }
  return Status::Ok();
}

}  // namespace

Status ValidateFeature(const Feature& feature) {
  ParameterCheck check;
  if (feature.id == 0) check.Fail("id 0 is no feature id");
  if (feature.id > kMaxFeatureId)
    check.Fail("id " + std::to_string(feature.id) + " is over the largest, 2^53 − 1");
  if (feature.consumed_by > kMaxFeatureId)
    check.Fail("consumed_by " + std::to_string(feature.consumed_by) + " is no feature id");
  CheckTexts(feature, check);
  std::visit(GeometryCheck{check}, feature.geometry);
  if (check.ok()) return Status::Ok();
  return Status::InvalidArgument(Named(feature) + ": " + check.error());
}

Status ValidateModel(const std::vector<Feature>& features) {
  std::unordered_map<std::uint64_t, const Feature*> by_id;
  for (const Feature& f : features) {
    ASBUILT_RETURN_IF_ERROR(ValidateFeature(f));
    if (!by_id.emplace(f.id, &f).second)
      return Status::InvalidArgument("feature id " + std::to_string(f.id) + " is used twice");
  }
  for (const Feature& f : features) {
    ASBUILT_RETURN_IF_ERROR(CheckConnections(f, by_id));
    ASBUILT_RETURN_IF_ERROR(CheckConsumption(f, by_id));
  }
  return CheckNoCycle(features, by_id);
}

std::vector<MissingScanSource> ScansMissingFrom(const std::vector<Feature>& features,
                                                const std::vector<std::uint32_t>& scan_ids) {
  const std::set<std::uint32_t> present(scan_ids.begin(), scan_ids.end());
  std::vector<MissingScanSource> missing;
  for (const Feature& f : features) {
    std::set<std::uint32_t> reported;
    for (const FeatureSource& s : f.sources)
      if (!present.contains(s.scan_id) && reported.insert(s.scan_id).second)
        missing.push_back({f.id, s.scan_id});
  }
  return missing;
}

}  // namespace asbuilt
