#include "tools/studio/studio_edit_routes.hpp"

#include <nlohmann/json.hpp>
#include <numbers>

#include "algorithms/model/feature_edit.hpp"
#include "engine/api/model_calls.hpp"
#include "tools/cli/model_make.hpp"
#include "tools/studio/studio_request.hpp"

namespace asbuilt::studio {
namespace {

using nlohmann::json;

// Body field `key` as [x, y, z]; `fallback` when absent and one is given.
Result<Vec3> Vector(const json& body, const char* key, std::optional<Vec3> fallback = {}) {
  if (!body.contains(key)) {
    if (fallback) return *fallback;
    return Status::BadInput(std::string(key) + ": missing (an [x, y, z])");
  }
  const json& v = body[key];
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
    return Status::BadInput(std::string(key) + ": not [x, y, z]");
  const Vec3 out{v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  for (double c : out)
    if (!std::isfinite(c)) return Status::BadInput(std::string(key) + ": not finite");
  return out;
}

// The body and its "ids"; kBadInput saying what is wrong.
Result<std::pair<json, std::vector<std::uint64_t>>> BodyWithIds(const ApiRequest& r) {
  ASBUILT_ASSIGN_OR_RETURN(json body, Body(r));
  ASBUILT_ASSIGN_OR_RETURN(std::vector<std::uint64_t> ids, Ids(body, "ids"));
  if (ids.empty()) return Status::BadInput("ids: no feature given");
  return std::pair{std::move(body), std::move(ids)};
}

}  // namespace

// POST /api/model/from-fit {"surface": a fit's or detection's JSON, "as", "primitive", "scan",
// "name", "rim", "trace", "section", "face", ...}: what `asbuilt model from-fit --surface FILE ...
// --json` makes (a steel member: "as": "steel", the face's plane, two "trace" points, "section").
ApiAnswer FromFit(State& s, const ApiRequest& r) {
  auto body = Body(r);
  if (!body.ok()) return Error(body.status());
  if (!body->contains("surface") || !(*body)["surface"].is_object())
    return Error(Status::BadInput("surface: not a JSON object (a fit's or a detection's JSON)"));
  cli::FromFitRequest request;
  try {
    request.as = body->value("as", std::string("pipe"));
    request.name = body->value("name", std::string());
    request.kind = body->value("kind", std::string("slip-on"));
    if (body->contains("primitive")) request.primitive = (*body)["primitive"].get<std::uint32_t>();
    if (body->contains("scan")) request.scan = (*body)["scan"].get<std::uint32_t>();
    request.rim = body->value("rim", std::vector<std::string>());
    request.trace = body->value("trace", std::vector<std::string>());
    request.thickness = body->value("thickness", 0.0);
    request.snap_degrees = body->value("snap_degrees", 5.0);
    request.sweep_degrees = body->value("sweep_degrees", 180.0);
    request.hub_diameter = body->value("hub_diameter", 0.0);
    request.hub_length = body->value("hub_length", 0.0);
    request.section = body->value("section", std::string());
    request.face = body->value("face", std::string("flange"));
  } catch (const json::exception& e) {
    return Error(
        Status::BadInput(std::string("a field of the request has the wrong type: ") + e.what()));
  }
  const std::string source = "the request's surface";
  auto surface = cli::ReadFitSurface((*body)["surface"].dump(), source, request);
  if (!surface.ok()) return Error(surface.status());
  auto scans = s.archive.Scans();  // the surface's scan may lie in a shard
  if (!scans.ok()) return Error(scans.status());
  return s.Edit([&](const FeatureModel& model, const ModelHead& head) {
    return cli::FromFitEdit(model, head, *scans, *surface, request, source);
  });
}

ApiAnswer Connect(State& s, const ApiRequest& r) {
  auto body = Body(r);
  if (!body.ok()) return Error(body.status());
  auto ids = Ids(*body, "ids");
  if (!ids.ok()) return Error(ids.status());
  if (ids->size() != 2) return Error(Status::BadInput("ids: connect joins two pipes"));
  const bool short_radius = body->value("short_radius", false);
  return s.Edit([&](const FeatureModel& model, const ModelHead& head) {
    return cli::ConnectEdit(model, head, (*ids)[0], (*ids)[1], short_radius);
  });
}

ApiAnswer Copy(State& s, const ApiRequest& r) {
  auto body = Body(r);
  if (!body.ok()) return Error(body.status());
  auto ids = Ids(*body, "ids");
  if (!ids.ok()) return Error(ids.status());
  const int count = body->value("count", 1);
  if (count < 1 || count > 100000) return Error(Status::BadInput("count: 1..100000"));
  auto step = Vector(*body, "step", Vec3{0, 0, 0});
  if (!step.ok()) return Error(step.status());
  return s.Edit([&](const FeatureModel& model, const ModelHead& head) {
    return CopyEdit(model, *ids, head.next_feature_id, count, *step);
  });
}

// POST /api/model/move {"ids", "by": [x, y, z]}: `model move IDS --by x,y,z`.
ApiAnswer Move(State& s, const ApiRequest& r) {
  auto body = BodyWithIds(r);
  if (!body.ok()) return Error(body.status());
  auto by = Vector(body->first, "by");
  if (!by.ok()) return Error(by.status());
  return s.Edit([&](const FeatureModel& model, const ModelHead&) {
    return MoveEdit(model, body->second, Translation(*by));
  });
}

// POST /api/model/rotate {"ids", "axis": [x, y, z], "about": [x, y, z] (default the origin),
// "deg"}: `model rotate IDS --axis --about --deg`.
ApiAnswer Rotate(State& s, const ApiRequest& r) {
  auto body = BodyWithIds(r);
  if (!body.ok()) return Error(body.status());
  auto axis = Vector(body->first, "axis");
  auto about = Vector(body->first, "about", Vec3{0, 0, 0});
  for (const Status& st : {axis.status(), about.status()})
    if (!st.ok()) return Error(st);
  const json& deg = body->first.contains("deg") ? body->first["deg"] : json();
  if (!deg.is_number() || !std::isfinite(deg.get<double>()))
    return Error(Status::BadInput("deg: not a number of degrees"));
  auto turn = Rotation(*axis, *about, deg.get<double>() * std::numbers::pi / 180);
  if (!turn.ok()) return Error(turn.status());
  return s.Edit([&](const FeatureModel& model, const ModelHead&) {
    return MoveEdit(model, body->second, *turn, "rotate");
  });
}

// POST /api/model/resize {"ids", "step"}: `model resize IDS --step N` (standard sizes up or down).
ApiAnswer Resize(State& s, const ApiRequest& r) {
  auto body = BodyWithIds(r);
  if (!body.ok()) return Error(body.status());
  const json& step = body->first.contains("step") ? body->first["step"] : json(1);
  if (!step.is_number_integer() || step.get<int>() < -10 || step.get<int>() > 10)
    return Error(Status::BadInput("step: a whole number of sizes, -10..10"));
  return s.Edit([&](const FeatureModel& model, const ModelHead&) {
    return cli::ResizeEdit(model, body->second, step.get<int>());
  });
}

// POST /api/model/delete {"ids"}: `model delete IDS`.
ApiAnswer Delete(State& s, const ApiRequest& r) {
  auto body = BodyWithIds(r);
  if (!body.ok()) return Error(body.status());
  return s.Edit(
      [&](const FeatureModel& model, const ModelHead&) { return DeleteEdit(model, body->second); });
}

ApiAnswer UndoRedo(State& s, bool undo) {
  auto answer = api::UndoRedoModel(s.store, s.options.archive, s.model, undo);
  if (!answer.ok()) return Error(answer.status());
  return {200, "application/json", *answer};
}

}  // namespace asbuilt::studio
