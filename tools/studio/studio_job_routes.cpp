#include "tools/studio/studio_job_routes.hpp"

#include <nlohmann/json.hpp>

#include "tools/studio/studio_fit_routes.hpp"
#include "tools/studio/studio_jobs.hpp"
#include "tools/studio/studio_request.hpp"

namespace asbuilt::studio {
namespace {

using nlohmann::json;

// The job id of /api/jobs/ID[/ACTION] and its action ("" for none).
Result<std::pair<std::uint64_t, std::string>> JobPath(const std::string& path) {
  const std::string rest = path.substr(std::string("/api/jobs/").size());
  const std::size_t slash = std::min(rest.find('/'), rest.size());
  const std::string id = rest.substr(0, slash);
  char* end = nullptr;
  const unsigned long long v = std::strtoull(id.c_str(), &end, 10);
  if (id.empty() || *end != '\0' || id.size() > 19)
    return Status::InvalidArgument("a job is /api/jobs/ID: '" + id + "' is not a job id");
  return std::pair{static_cast<std::uint64_t>(v),
                   slash < rest.size() ? rest.substr(slash + 1) : std::string()};
}

// A parameter's value as the text the job's declaration parses: strings as they are, numbers
// and flags as JSON writes them ("0.004", "true").
Result<std::string> ParameterText(const std::string& key, const json& value) {
  if (value.is_string()) return value.get<std::string>();
  if (value.is_number() || value.is_boolean()) return value.dump();
  return Status::BadInput("parameters." + key + ": not a string, number or true/false");
}

}  // namespace

// POST /api/jobs {"job": NAME, "scan": ID or name (default every scan), "parameters": {...}}:
// 202 with the job (Describe); 400 for a bad name or parameter, 409 while another job writes
// (this one writing too), 503 when the studio runs its limit of jobs.
ApiAnswer StartJob(State& s, const ApiRequest& r) {
  auto body = Body(r);
  if (!body.ok()) return Error(body.status());
  if (!body->contains("job") || !(*body)["job"].is_string())
    return Error(Status::BadInput("job: missing (a name of GET /api/jobs's \"available\")"));
  std::string scan;
  if (body->contains("scan")) {
    const json& v = (*body)["scan"];
    if (v.is_number_unsigned())
      scan = std::to_string(v.get<std::uint64_t>());
    else if (v.is_string())
      scan = v.get<std::string>();
    else
      return Error(Status::BadInput("scan: not a scan id or name"));
  }
  ParameterTexts texts;
  if (body->contains("parameters")) {
    const json& parameters = (*body)["parameters"];
    if (!parameters.is_object())
      return Error(Status::BadInput("parameters: not an object of names and values"));
    for (const auto& [key, value] : parameters.items()) {
      auto text = ParameterText(key, value);
      if (!text.ok()) return Error(text.status());
      texts.Set(key, *text);
    }
  }
  StudioJobs::Refusal refusal = StudioJobs::Refusal::kNone;
  auto id = s.jobs->Start((*body)["job"].get<std::string>(), scan, texts, &refusal);
  if (!id.ok()) {
    ApiAnswer answer = Error(id.status());
    if (refusal == StudioJobs::Refusal::kLocked) answer.status = 409;
    if (refusal == StudioJobs::Refusal::kOverloaded) answer.status = 503;
    return answer;
  }
  auto described = s.jobs->Describe(*id);
  if (!described.ok()) return Error(described.status());
  return Json(*described, 202);
}

ApiAnswer ListJobs(State& s, const ApiRequest&) {
  return Json(s.jobs->List());
}

// GET /api/jobs/ID: the job's state, progress and, once ended, its result or error; a fit's
// region so far also in web-map pixels (studio_fit_routes.hpp).
ApiAnswer GetJob(State& s, const ApiRequest& r) {
  auto path = JobPath(r.path);
  if (!path.ok()) return Error(path.status());
  if (!path->second.empty())
    return Error(Status::NotFound("no API call " + r.path + " (GET /api/jobs/ID)"));
  auto described = s.jobs->Describe(path->first);
  if (!described.ok()) return Error(described.status());
  AddRegionPixels(s, *described);
  return Json(*described);
}

// POST /api/jobs/ID/cancel: raises the job's cancel flag; answers the job (still "running" until
// it has stopped, then "cancelled" with what it had committed kept).
ApiAnswer JobAction(State& s, const ApiRequest& r) {
  auto path = JobPath(r.path);
  if (!path.ok()) return Error(path.status());
  if (path->second != "cancel")
    return Error(Status::NotFound("no API call " + r.path + " (POST /api/jobs/ID/cancel)"));
  if (Status cancelled = s.jobs->Cancel(path->first); !cancelled.ok()) return Error(cancelled);
  auto described = s.jobs->Describe(path->first);
  if (!described.ok()) return Error(described.status());
  return Json(*described);
}

}  // namespace asbuilt::studio
