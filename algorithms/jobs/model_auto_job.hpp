// The `model_auto` job (`asbuilt model ARCHIVE auto`, the query API's `run model_auto`):
// detection over the chosen scans (the detect job's, labels layers written), their primitives in
// the world frame, the piping modelled automatically from all of them
// (algorithms/model/construct/auto_model.hpp) and written to the archive's feature model as one
// new version (storage/model_store.hpp), so `model undo` takes the whole run back.
//
// Owns: the job's parameters (snap_tolerance, max_joint_gap, max_run_gap, min_points, replace),
// the renumbering of the made features into the model's ids, the replace rule and the result:
// the counts, what was not explained and why, the features made ("asbuilt-model-auto" v1).
// Replace rule: features whose sources all name scans of this run came from an earlier run on
// them; a run refuses while they exist unless `replace` removes them in the same version.
// Features without sources (made by hand) are never removed.
// Thread-safety: the entry is immutable; a run is one call on one thread.
#pragma once

#include "engine/jobs/job.hpp"

namespace asbuilt {

const JobEntry& ModelAutoJobEntry();

}  // namespace asbuilt
