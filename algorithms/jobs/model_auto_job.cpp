#include "algorithms/jobs/model_auto_job.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "algorithms/jobs/detect_job.hpp"
#include "algorithms/jobs/model_input_codec.hpp"
#include "algorithms/jobs/snap_report.hpp"
#include "algorithms/model/construct/auto_model.hpp"
#include "algorithms/model/construct/world_primitives.hpp"
#include "algorithms/model/feature_json.hpp"
#include "engine/run/archive_lock.hpp"
#include "engine/run/first_error.hpp"
#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "storage/model_store.hpp"

namespace asbuilt {
namespace {

using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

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
          {"elbow_legs_found_in_points", c.elbow_legs_found},
          {"ends_extended_along_points", c.ends_extended},
          {"hidden_gaps_closed", c.gaps_closed},
          {"primitives_used", c.primitives_used},
          {"primitives_unexplained", c.primitives_unexplained},
          {"primitives_other", c.primitives_other}};
}

// Refuses before detecting, not after: a run that cannot be written is not started.
Status RefuseEarlierRun(const TileStore& base, const std::set<std::uint32_t>& scan_ids,
                        const ParameterValues& parameters) {
  ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, base.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const FeatureModel model, ReadModel(snapshot));
  const auto earlier = MadeFrom(model, scan_ids);
  if (!earlier.empty() && !parameters.Flag("replace"))
    return Status::InvalidArgument(
        "the model already has " + std::to_string(earlier.size()) +
        " features made from these scans (an earlier run): --replace makes them again");
  return Status::Ok();
}

// Detection of `scans` (one store's) and their primitives in the world frame.
Result<ModelAutoInput> DetectInput(const JobContext& context, const std::vector<ScanInfo>& scans) {
  DetectOptions detect;
  detect.min_points = static_cast<std::uint64_t>(context.parameters.Integer("min_points"));
  ModelAutoInput input;
  for (std::size_t index = 0; index < scans.size(); ++index) {
    ASBUILT_ASSIGN_OR_RETURN(
        const DetectResult detected,
        DetectAndLabelScan(context, detect, scans[index], index, scans.size()));
    const auto world = WorldPrimitives(detected, scans[index].id, scans[index].pose);
    input.primitives.insert(input.primitives.end(), world.begin(), world.end());
    input.scans.push_back(scans[index].id);
  }
  return input;
}

// The joining: the model of every chosen scan's primitives written into `base` as one version,
// and the job's result. REQUIRES: the caller holds base's archive lock.
Result<JobResult> Join(TileStore& base, const ParameterValues& parameters,
                       const ModelAutoInput& input, const PointsInBox& points,
                       const FlaggedPointsInBox& steel_points,
                       const std::uint64_t& point_reads_failed,
                       const std::vector<std::uint32_t>* archive_scans) {
  AutoModelOptions options;
  options.construct.snap_tolerance = parameters.Number("snap_tolerance");
  options.max_joint_gap = parameters.Number("max_joint_gap");
  options.max_run_gap = parameters.Number("max_run_gap");
  const std::set<std::uint32_t> scan_ids(input.scans.begin(), input.scans.end());
  ASBUILT_RETURN_IF_ERROR(RefuseEarlierRun(base, scan_ids, parameters));
  const std::vector<ModelInputPrimitive>& primitives = input.primitives;
  ASBUILT_ASSIGN_OR_RETURN(const StandardsCatalogue* catalogue, Standards());
  // What the searches read, for the summary: where the joining's time goes.
  std::uint64_t boxes = 0, points_read = 0;
  double reading = 0;
  const PointsInBox counted = !points ? PointsInBox{} : [&](const Vec3& min, const Vec3& max) {
    const auto start = Clock::now();
    std::vector<Vec3> found = points(min, max);
    reading += Seconds(start);
    ++boxes;
    points_read += found.size();
    return found;
  };
  const FlaggedPointsInBox counted_steel =
      !steel_points ? FlaggedPointsInBox{} : [&](const Vec3& min, const Vec3& max) {
        const auto start = Clock::now();
        FlaggedPoints found = steel_points(min, max);
        reading += Seconds(start);
        ++boxes;
        points_read += found.points.size();
        return found;
      };
  const auto start = Clock::now();
  AutoModel made =
      ModelPipingAutomatically(primitives, *catalogue, options, counted, counted_steel);
  const double joining = Seconds(start);
  ModelEdit edit;
  {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, base.Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(const ModelHead head, ReadModelHead(snapshot));
    ASBUILT_ASSIGN_OR_RETURN(const FeatureModel model, ReadModel(snapshot));
    Renumber(made.features, head.next_feature_id);
    if (parameters.Flag("replace")) edit.removed = MadeFrom(model, scan_ids);
  }
  const AutoModelCounts& c = made.counts;
  edit.description = "model auto: " + std::to_string(c.pipes) + " pipes, " +
                     std::to_string(c.elbows) + " elbows, " + std::to_string(c.tees) + " tees, " +
                     std::to_string(c.reducers) + " reducers, " + std::to_string(c.flanges) +
                     " flanges from " + std::to_string(scan_ids.size()) + " scans";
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
    ASBUILT_ASSIGN_OR_RETURN(
        const ModelVersion version,
        archive_scans ? ApplyModelEdit(base, edit, *archive_scans) : ApplyModelEdit(base, edit));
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
  char line[200];
  std::snprintf(line, sizeof line,
                "model auto: %zu primitive(s) of %zu scan(s) joined in %.2f s, %.2f s of it "
                "reading %llu point(s) in %llu box(es)\n",
                primitives.size(), scan_ids.size(), joining, reading,
                static_cast<unsigned long long>(points_read),
                static_cast<unsigned long long>(boxes));
  report.summary += line;
  report.json = out.dump();
  return report;
}

std::set<std::uint32_t> IdsOf(const std::vector<ScanInfo>& scans) {
  std::set<std::uint32_t> ids;
  for (const ScanInfo& scan : scans)
    ids.insert(scan.id);
  return ids;
}

Result<JobResult> RunModelAutoJob(const JobContext& context) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans,
                           SelectScans(context.store, context.options.scan));
  const std::set<std::uint32_t> scan_ids = IdsOf(scans);
  ASBUILT_RETURN_IF_ERROR(RequireNormals(context, scans));
  ASBUILT_RETURN_IF_ERROR(RefuseEarlierRun(context.store, scan_ids, context.parameters));
  ASBUILT_ASSIGN_OR_RETURN(const ModelAutoInput input, DetectInput(context, scans));
  if (CancelRequested(context.cancel)) return Status::Cancelled("model auto cancelled");
  std::uint64_t point_reads_failed = 0;
  const PointsInBox points = ArchivePointsInBox(
      context.store, std::vector<std::uint32_t>(scan_ids.begin(), scan_ids.end()), context.cancel,
      point_reads_failed);
  const FlaggedPointsInBox steel_points = ArchiveFlaggedPointsInBox(
      context.store, std::vector<std::uint32_t>(scan_ids.begin(), scan_ids.end()), context.cancel,
      point_reads_failed);
  return Join(context.store, context.parameters, input, points, steel_points, point_reads_failed,
              nullptr);
}

// The per-store half: detection of the store's chosen scans, the primitives as the codec's text.
Result<JobResult> RunModelAutoDetectJob(const JobContext& context) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans,
                           SelectScans(context.store, context.options.scan));
  ASBUILT_RETURN_IF_ERROR(RequireNormals(context, scans));
  ASBUILT_ASSIGN_OR_RETURN(const ModelAutoInput input, DetectInput(context, scans));
  if (CancelRequested(context.cancel)) return Status::Cancelled("model auto cancelled");
  JobResult result;
  result.json = EncodeModelInput(input);
  return result;
}

constexpr JobEntry kModelAutoJob{
    "model_auto",
    "detect primitives over whole scans (needs the `normals` layer) and model their piping — "
    "standard pipes, flanges, elbows, tees, reducers, connected — as one new model version",
    true, kModelAutoParameters, RunModelAutoJob};

constexpr JobEntry kModelAutoDetectJob{
    "model_auto_detect",
    "model auto's detection over one store's scans (needs the `normals` layer): writes layer "
    "`labels` and returns the primitives in the world frame",
    true, kModelAutoParameters, RunModelAutoDetectJob};

}  // namespace

const JobEntry& ModelAutoJobEntry() {
  return kModelAutoJob;
}

const JobEntry& ModelAutoDetectJobEntry() {
  return kModelAutoDetectJob;
}

Status CheckModelAutoJob(std::span<const TileStore* const> stores, const std::string& scan,
                         const ParameterTexts& texts) {
  ASBUILT_ASSIGN_OR_RETURN(const ParameterValues parameters,
                           ParseParameters(kModelAutoParameters, texts));
  std::set<std::uint32_t> scan_ids;
  for (const TileStore* store : stores) {
    ASBUILT_ASSIGN_OR_RETURN(std::vector<ScanInfo> scans, ReadScans(*store));
    if (!scan.empty()) {
      const auto chosen = FindScan(scans, scan);
      scans = chosen.ok() ? std::vector<ScanInfo>{*chosen} : std::vector<ScanInfo>{};
    }
    if (scans.empty()) continue;
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store->Snapshot());
    ASBUILT_RETURN_IF_ERROR(
        RequireCompleteLayer(snapshot, scans, layers::kNormals, "normals", "normals"));
    scan_ids.merge(IdsOf(scans));
  }
  if (scan_ids.empty())
    return Status::NotFound(stores.front()->directory() + ": holds no scan" +
                            (scan.empty() ? "" : " '" + scan + "'"));
  return RefuseEarlierRun(*stores.front(), scan_ids, parameters);
}

Result<JobResult> JoinModelAuto(TileStore& base, const std::vector<std::uint32_t>& archive_scans,
                                const ParameterTexts& texts, const ModelAutoInput& input,
                                const PointsInBox& points, const FlaggedPointsInBox& steel_points,
                                const std::uint64_t& point_reads_failed) {
  ASBUILT_ASSIGN_OR_RETURN(const ParameterValues parameters,
                           ParseParameters(kModelAutoParameters, texts));
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock,
                           ArchiveLock::Acquire(base.directory(), "model_auto"));
  return Join(base, parameters, input, points, steel_points, point_reads_failed, &archive_scans);
}

}  // namespace asbuilt
