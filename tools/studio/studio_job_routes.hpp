// The studio's routes of long jobs (StudioJobs): start one (detect, model_auto, smooth, ... — the
// job table's and the visitor table's names, run by the functions the CLI runs), list them,
// poll one's progress, cancel it. Starting and cancelling are POSTs: the server lets them
// through on a writable studio with the token only.
// Thread-safety: as StudioApi::Handle.
#pragma once

#include "tools/studio/studio_state.hpp"

namespace asbuilt::studio {

ApiAnswer StartJob(State& s, const ApiRequest& r);   // POST /api/jobs
ApiAnswer ListJobs(State& s, const ApiRequest& r);   // GET /api/jobs
ApiAnswer GetJob(State& s, const ApiRequest& r);     // GET /api/jobs/ID
ApiAnswer JobAction(State& s, const ApiRequest& r);  // POST /api/jobs/ID/cancel

}  // namespace asbuilt::studio
