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
// Over several stores — an unmerged archive's base and shards, in one process or with
// `--cluster` (tools/cluster/cluster_model.hpp) — the job runs in two halves: each store's
// detection ("model_auto_detect", by the store's one writer), whose primitives travel as text
// (model_input_codec.hpp), then one joining of every scan's primitives, the points read across
// the stores, written into the base. The joining is not split: every search of the points
// starts from what the steps before it made (runs merged, branches found, flanges placed), so
// its boxes are not known before it runs.
// Thread-safety: the entries are immutable; a run is one call on one thread.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "algorithms/jobs/model_input_codec.hpp"
#include "engine/jobs/job.hpp"

namespace asbuilt {

const JobEntry& ModelAutoJobEntry();

// The per-store half (the job's parameters): the normals of the store's chosen scans required,
// each detected and its labels layer written as the whole job writes it; the result's json is
// the scans' ModelAutoInput (EncodeModelInput), its summary empty.
const JobEntry& ModelAutoDetectJobEntry();

// What the job checks before it detects, over every store (`stores`, the base first): the
// parameters, the chosen scans (`scan`: id or name; empty: all) with complete normals, and an
// earlier run's features from them refused unless `replace` (kInvalidArgument, kNotFound).
Status CheckModelAutoJob(std::span<const TileStore* const> stores, const std::string& scan,
                         const ParameterTexts& texts);

// The joining half under `base`'s archive lock: the model of `input` (every chosen scan's,
// JoinModelInputs), `points` (and `steel_points`, with their flags, for the steel search) read
// across the stores, written into `base` as one version, its sources checked against
// `archive_scans` (every store's scan ids); the result one process returns.
// `point_reads_failed` is the count both readers keep.
Result<JobResult> JoinModelAuto(TileStore& base, const std::vector<std::uint32_t>& archive_scans,
                                const ParameterTexts& texts, const ModelAutoInput& input,
                                const PointsInBox& points, const FlaggedPointsInBox& steel_points,
                                const std::uint64_t& point_reads_failed);

}  // namespace asbuilt
