#include "tools/studio/studio_api.hpp"

#include <functional>
#include <nlohmann/json.hpp>
#include <string_view>
#include <vector>

#include "tools/studio/studio_edit_routes.hpp"
#include "tools/studio/studio_fit_routes.hpp"
#include "tools/studio/studio_image_routes.hpp"
#include "tools/studio/studio_job_routes.hpp"
#include "tools/studio/studio_mesh.hpp"
#include "tools/studio/studio_model_routes.hpp"
#include "tools/studio/studio_request.hpp"
#include "tools/studio/studio_state.hpp"

namespace asbuilt::studio {
namespace {

using Route = std::function<ApiAnswer(State&, const ApiRequest&)>;

struct RouteEntry {
  const char* method;
  const char* path;  // exact, or a prefix when it ends in '/'
  Route run;
};

const std::vector<RouteEntry>& Routes() {
  static const std::vector<RouteEntry> routes = {
      {"GET", "/api/server", ServerInfo},
      {"GET", "/api/scans", Scans},
      {"GET", "/api/tiles/", Tile},
      {"GET", "/api/image", Image},
      {"GET", "/api/view", View},
      {"GET", "/api/pick", PickPoint},
      {"GET", "/api/points", Points},
      {"GET", "/api/mesh",
       [](State& s, const ApiRequest& r) {
         bool too_large = false;
         auto answer = MeshCall(s.archive, s.options, r, too_large);
         return answer.ok() ? *answer : Error(answer.status(), too_large);
       }},
      {"GET", "/api/fit", Fit},
      {"POST", "/api/fit", StartFit},
      {"GET", "/api/model", Model},
      {"GET", "/api/model/history", History},
      {"GET", "/api/model/outlines", Outlines},
      {"GET", "/api/model/lines", Lines},
      {"GET", "/api/model/export.step", ExportStep},
      {"POST", "/api/model/from-fit", FromFit},
      {"POST", "/api/model/connect", Connect},
      {"POST", "/api/model/copy", Copy},
      {"POST", "/api/model/move", Move},
      {"POST", "/api/model/rotate", Rotate},
      {"POST", "/api/model/resize", Resize},
      {"POST", "/api/model/delete", Delete},
      {"POST", "/api/model/undo", [](State& s, const ApiRequest&) { return UndoRedo(s, true); }},
      {"POST", "/api/model/redo", [](State& s, const ApiRequest&) { return UndoRedo(s, false); }},
      {"GET", "/api/jobs", ListJobs},
      {"POST", "/api/jobs", StartJob},
      {"GET", "/api/jobs/", GetJob},
      {"POST", "/api/jobs/", JobAction},
  };
  return routes;
}

}  // namespace

StudioApi::StudioApi(const FederatedArchive& archive, StudioApiOptions options,
                     api::ModelFunctions model)
    : state_(new State{archive,
                       *archive.stores().front(),
                       std::move(options),
                       std::move(model),
                       {},
                       {},
                       {},
                       {},
                       {},
                       0,
                       nullptr,
                       {},
                       0,
                       nullptr}) {
  state_->cells = std::make_unique<TileCache>(state_->options.cells_cache_bytes);
  StudioJobOptions jobs;
  jobs.archive = state_->options.archive;
  jobs.jobs = state_->options.jobs;
  jobs.visitors = state_->options.visitors;
  jobs.threads = state_->options.budget.threads;
  jobs.memory_bytes = state_->options.job_memory_bytes;
  // A job that wrote has committed: the next request's Refresh drops what it made stale; this
  // one makes it so before the job is reported done.
  jobs.written = [state = state_.get()] { (void)state->Refresh(); };
  state_->jobs = std::make_unique<StudioJobs>(archive, std::move(jobs));
}

StudioApi::~StudioApi() = default;

ApiAnswer StudioApi::Handle(const ApiRequest& request) {
  bool path_known = false;
  for (const RouteEntry& route : Routes()) {
    const std::string_view path = route.path;
    const bool match = path.ends_with('/') ? request.path.starts_with(path) : request.path == path;
    if (!match) continue;
    path_known = true;
    if (request.method != route.method) continue;
    try {
      // Another process (a CLI, a job of `serve`) may have written the archive since the last
      // request: what the caches hold from before is dropped.
      if (auto fresh = state_->Refresh(); !fresh.ok()) return Error(fresh.status());
      return route.run(*state_, request);
    } catch (const std::exception& e) {  // the API edge: a bug answers 500, the server lives on
      return Error(Status::Internal(e.what()));
    }
  }
  if (path_known)
    return Json(
        {{"error", "[invalidArgument] " + request.method + " is not a method of " + request.path}},
        405);
  return Json({{"error", "[notFound] no API call " + request.path}}, 404);
}

}  // namespace asbuilt::studio
