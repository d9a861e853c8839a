// StudioApi: the browser studio's HTTP API (`/api/...`) as plain requests and answers, over the
// same functions the Cap'n Proto service and the CLI call — engine/api's render calls (image,
// pick) and model calls (the model, its history, ApplyEdit, undo/redo), the fit job of the job
// table, the model edits of tools/cli/model_make.hpp (from-fit, connect) and CopyEdit, the STEP
// export of algorithms/model/solids, and one pyramid tile on demand (engine/imaging/
// pyramid_tile.hpp), and long jobs (detect, model_auto, smooth, ...) of the job and visitor tables
// with progress and cancel (studio_jobs.hpp). No call is implemented twice: the studio only turns
// web-map pixels into the directions and cells those functions take, and their results into JSON.
//
// Owns: the routes and their parameters, the status of each error (400 bad input, 404 not found,
// 409 the archive is locked, 413 too large, 422 unsupported, 500 others) with a message, the
// shading of the tile pyramid and the views (one sampled pass over a scan per kind, not per tile
// or view), the tiles answered (a bounded cache, least recently used out).
// Not owned: HTTP, limits, tokens (studio_server.hpp): Handle trusts that a write was allowed.
// Thread-safety: Handle may be called from many threads at once.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>

#include "engine/api/model_functions.hpp"
#include "engine/api/render_calls.hpp"
#include "engine/archive/archive_federation.hpp"
#include "engine/jobs/job.hpp"
#include "engine/visit/visitor_registry.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt::studio {

struct ApiRequest {
  std::string method;  // GET, POST, ...
  std::string path;    // "/api/pick"
  std::map<std::string, std::string> query;
  std::string body;
};

struct ApiAnswer {
  int status = 200;
  std::string content_type = "application/json";
  std::string body;
};

struct StudioApiOptions {
  std::string archive;  // the path as given: STEP's model name, the archive lock
  bool writable = false;
  api::CallBudget budget;  // of one call
  std::string version;
  // The long jobs (studio_jobs.hpp): the tables they are found in, the memory of one job.
  std::span<const JobEntry> jobs;
  std::span<const VisitorEntry> visitors;
  std::uint64_t job_memory_bytes = 512ull << 20;
  // The decoded cells of tiles that views and picks share (state's TileCache).
  std::uint64_t cells_cache_bytes = 256ull << 20;
};

class StudioApi {
 public:
  // `archive`: its base (writable or not) holds the model and takes every write; reads of a scan
  // go to the store holding it (an unmerged --cluster job's shard, read-only).
  StudioApi(const FederatedArchive& archive, StudioApiOptions options, api::ModelFunctions model);
  ~StudioApi();
  StudioApi(const StudioApi&) = delete;
  StudioApi& operator=(const StudioApi&) = delete;

  // The answer to one request under /api/ (404 for a path it does not know, 405 for a method).
  ApiAnswer Handle(const ApiRequest& request);

  struct State;  // the routes' shared state (studio_api.cpp)

 private:
  std::unique_ptr<State> state_;
};

}  // namespace asbuilt::studio
