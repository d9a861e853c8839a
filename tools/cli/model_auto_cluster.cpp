#include "tools/cli/model_auto_cluster.hpp"

#include <cstdio>
#include <nlohmann/json.hpp>

#include "algorithms/jobs/model_auto_job.hpp"
#include "algorithms/labels_layer.hpp"
#include "algorithms/model/construct/world_primitives.hpp"
#include "engine/archive/archive_federation.hpp"
#include "tools/cli/cluster_command.hpp"

namespace asbuilt::cli {
namespace {

// Rank 0's (or the one process's) joining of every store's primitives, written into the base.
Status Join(const ModelAutoRun& run, const std::vector<std::string>& reports) {
  std::vector<ModelAutoInput> inputs;
  for (const std::string& text : reports) {
    ASBUILT_ASSIGN_OR_RETURN(ModelAutoInput input, DecodeModelInput(text));
    inputs.push_back(std::move(input));
  }
  const ModelAutoInput input = JoinModelInputs(std::move(inputs));
  // The base writable (the model is written there), the shards read-only; one environment for
  // each store in this process.
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive archive,
                           FederatedArchive::Open(run.archive, StoreOptions{}));
  std::uint64_t point_reads_failed = 0;
  const PointsInBox points =
      ArchivePointsInBox(archive.StorePointers(), input.scans, nullptr, point_reads_failed);
  const FlaggedPointsInBox steel_points =
      ArchiveFlaggedPointsInBox(archive.StorePointers(), input.scans, nullptr, point_reads_failed);
  std::vector<std::uint32_t> archive_scans;
  {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, archive.Scans());
    for (const ScanInfo& scan : scans)
      archive_scans.push_back(scan.id);
  }
  ASBUILT_ASSIGN_OR_RETURN(const JobResult result,
                           JoinModelAuto(*archive.stores().front(), archive_scans, run.texts, input,
                                         points, steel_points, point_reads_failed));
  if (run.json) std::printf("%s\n", nlohmann::json::parse(result.json).dump(2).c_str());
  if (!run.quiet) std::fputs(result.summary.c_str(), stderr);
  return Status::Ok();
}

}  // namespace

Status RunModelAutoAcrossStores(const ModelAutoRun& run, Invocation& invocation) {
  cluster::ClusterJob job;
  job.task = "model auto";
  job.archive = run.archive;
  job.scan = run.scan;
  job.outputs = {{std::string(kLabelsLayer), LayerKind::kValues}};
  job.progress = run.options.progress;
  job.memory_bytes = run.options.memory_bytes;
  // Refused before any store detects, as one process refuses before detecting.
  job.prepare = [&run]() -> Status {
    StoreOptions read;
    read.read_only = true;
    ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive archive,
                             FederatedArchive::Open(run.archive, read));
    return CheckModelAutoJob(archive.StorePointers(), run.scan, run.texts);
  };
  job.work = [&run](TileStore& store, const JobStore&, const JobObserver* observer,
                    const std::atomic<bool>* cancel) -> Result<std::string> {
    ASBUILT_ASSIGN_OR_RETURN(
        const JobResult result,
        RunJob(store, ModelAutoDetectJobEntry(), run.texts, run.options, cancel, observer));
    return result.json;
  };
  const ClusterFinish finish = [&run](const std::vector<std::string>& reports) {
    return Join(run, reports);
  };
  if (!run.cluster.empty())  // the closing line on stderr: stdout is the JSON
    return RunClusterCommand(run.cluster, invocation, job, finish, stderr);
  ASBUILT_RETURN_IF_ERROR(job.prepare());
  return RunOverShards(job, finish);
}

}  // namespace asbuilt::cli
