#include "algorithms/jobs/model_auto_job.hpp"

#include <algorithm>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "algorithms/jobs/detect_job.hpp"
#include "algorithms/jobs/snap_report.hpp"
#include "algorithms/model/construct/auto_model.hpp"
#include "algorithms/model/construct/world_primitives.hpp"
#include "algorithms/model/feature_json.hpp"
#include "engine/run/first_error.hpp"
#include "storage/model_store.hpp"

namespace asbuilt {
namespace {

constexpr ParameterSpec kModelAutoParameters[] = {
    kSnapToleranceParameter,
    {.name = "max_joint_gap",
     .type = ParameterType::kNumber,
     .default_text = "1",
     .help = "Missing data bridged at an elbow, tee or reducer, metres",
     .min = 0,
     .max = 10},
    {.name = "max_run_gap",
     .type = ParameterType::kNumber,
     .default_text = "2",
     .help = "Gap between pieces of one straight run (occlusion), metres",
     .min = 0,
     .max = 50},
    {.name = "min_points",
     .type = ParameterType::kInteger,
     .default_text = "400",
     .help = "Smallest primitive detection keeps, points",
     .min = 10,
     .max = 1 << 30},
    {.name = "replace",
     .type = ParameterType::kFlag,
     .default_text = "false",
     .help = "Remove the features an earlier run made from these scans, in the same version"},
};

// The features made from `scans` only (an earlier run's), by id.
std::vector<std::uint64_t> MadeFrom(const FeatureModel& model,
                                    const std::set<std::uint32_t>& scans) {
  std::vector<std::uint64_t> ids;
  for (const Feature& f : model.features) {
    if (f.sources.empty()) continue;
    const bool ours = std::all_of(f.sources.begin(), f.sources.end(),
                                  [&](const FeatureSource& s) { return scans.count(s.scan_id); });
    if (ours) ids.push_back(f.id);
  }
  return ids;
}

// The made features renumbered from `first` (their ids 1..n in order), connections too.
void Renumber(std::vector<Feature>& features, std::uint64_t first) {
  for (Feature& f : features) {
    f.id += first - 1;
    for (Connection& c : f.connections)
      c.other += first - 1;
  }
}

nlohmann::json CountsJson(const AutoModelCounts& c) {
  return {{"pipes", c.pipes},
          {"elbows", c.elbows},
          {"tees", c.tees},
          {"reducers", c.reducers},
          {"flanges", c.flanges},
          {"steel", c.steel},
          {"steel_flagged_left_out", c.steel_flagged},
          {"round_bars", c.round_bars},
          {"flanges_found_in_points", c.rims_found},
          {"branches_found_in_points", c.branches_found},
          {"ends_extended_along_points", c.ends_extended},
          {"hidden_gaps_closed", c.gaps_closed},
          {"primitives_used", c.primitives_used},
          {"primitives_unexplained", c.primitives_unexplained},
          {"primitives_other", c.primitives_other}};
}

Result<JobResult> RunModelAutoJob(const JobContext& context) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans,
                           SelectScans(context.store, context.options.scan));
  DetectOptions detect;
  detect.min_points = static_cast<std::uint64_t>(context.parameters.Integer("min_points"));
  AutoModelOptions options;
  options.construct.snap_tolerance = context.parameters.Number("snap_tolerance");
  options.max_joint_gap = context.parameters.Number("max_joint_gap");
  options.max_run_gap = context.parameters.Number("max_run_gap");
  std::set<std::uint32_t> scan_ids;
  for (const ScanInfo& scan : scans)
    scan_ids.insert(scan.id);
  ASBUILT_RETURN_IF_ERROR(RequireNormals(context, scans));
  {  // Refuse before detecting, not after: a run that cannot be written is not started.
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, context.store.Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(const FeatureModel model, ReadModel(snapshot));
    const auto earlier = MadeFrom(model, scan_ids);
    if (!earlier.empty() && !context.parameters.Flag("replace"))
      return Status::InvalidArgument(
          "the model already has " + std::to_string(earlier.size()) +
          " features made from these scans (an earlier run): --replace makes them again");
  }
  std::vector<ModelInputPrimitive> primitives;
  for (std::size_t index = 0; index < scans.size(); ++index) {
    ASBUILT_ASSIGN_OR_RETURN(
        const DetectResult detected,
        DetectAndLabelScan(context, detect, scans[index], index, scans.size()));
    const auto world = WorldPrimitives(detected, scans[index].id, scans[index].pose);
    primitives.insert(primitives.end(), world.begin(), world.end());
  }
  if (CancelRequested(context.cancel)) return Status::Cancelled("model auto cancelled");
  ASBUILT_ASSIGN_OR_RETURN(const StandardsCatalogue* catalogue, Standards());
  std::uint64_t point_reads_failed = 0;
  const PointsInBox points = ArchivePointsInBox(
      context.store, std::vector<std::uint32_t>(scan_ids.begin(), scan_ids.end()), context.cancel,
      point_reads_failed);
  const FlaggedPointsInBox steel_points = ArchiveFlaggedPointsInBox(
      context.store, std::vector<std::uint32_t>(scan_ids.begin(), scan_ids.end()), context.cancel,
      point_reads_failed);
  AutoModel made = ModelPipingAutomatically(primitives, *catalogue, options, points, steel_points);
  ModelEdit edit;
  {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, context.store.Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(const ModelHead head, ReadModelHead(snapshot));
    ASBUILT_ASSIGN_OR_RETURN(const FeatureModel model, ReadModel(snapshot));
    Renumber(made.features, head.next_feature_id);
    if (context.parameters.Flag("replace")) edit.removed = MadeFrom(model, scan_ids);
  }
  const AutoModelCounts& c = made.counts;
  edit.description = "model auto: " + std::to_string(c.pipes) + " pipes, " +
                     std::to_string(c.elbows) + " elbows, " + std::to_string(c.tees) + " tees, " +
                     std::to_string(c.reducers) + " reducers, " + std::to_string(c.flanges) +
                     " flanges from " + std::to_string(scans.size()) + " scans";
  edit.added = made.features;
  nlohmann::json out{{"format", "asbuilt-model-auto"},
                     {"version", 1},
                     {"frame", "world"},
                     {"scans", std::vector<std::uint32_t>(scan_ids.begin(), scan_ids.end())},
                     {"primitives", primitives.size()},
                     {"counts", CountsJson(c)},
                     {"removed", edit.removed.size()},
                     {"point_reads_failed", point_reads_failed},
                     {"unexplained", nlohmann::json::array()},
                     {"ambiguous", nlohmann::json::array()},
                     {"features", nlohmann::json::array()}};
  for (const UnexplainedPrimitive& u : made.unexplained)
    out["unexplained"].push_back(
        {{"scan", u.scan_id}, {"primitive", u.label}, {"type", u.type}, {"why", u.why}});
  // Pipes whose diameter fits an ASME and a JIS size and whose run had no flange to decide.
  for (const AmbiguousSize& a : made.ambiguous)
    out["ambiguous"].push_back({{"feature", a.feature}, {"size", a.size}, {"or", a.other}});
  for (const Feature& f : made.features)
    out["features"].push_back(FeatureJson(f));
  JobResult report;
  if (!edit.added.empty() || !edit.removed.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(const ModelVersion version, ApplyModelEdit(context.store, edit));
    out["model_version"] = version.id;
    report.summary = edit.description + ": version " + std::to_string(version.id) + "\n";
  } else {
    out["model_version"] = nullptr;
    report.summary = "model auto: nothing modelled from " + std::to_string(primitives.size()) +
                     " primitives; the model is unchanged\n";
  }
  if (!made.unexplained.empty())
    report.summary += std::to_string(made.unexplained.size()) +
                      " cylinders not explained (\"unexplained\" in --json says why)\n";
  report.json = out.dump();
  return report;
}

constexpr JobEntry kModelAutoJob{
    "model_auto",
    "detect primitives over whole scans (needs the `normals` layer) and model their piping — "
    "standard pipes, flanges, elbows, tees, reducers, connected — as one new model version",
    true, kModelAutoParameters, RunModelAutoJob};

}  // namespace

const JobEntry& ModelAutoJobEntry() {
  return kModelAutoJob;
}

}  // namespace asbuilt
