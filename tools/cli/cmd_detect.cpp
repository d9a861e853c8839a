// `asbuilt detect ARCHIVE [--scan ID] -o primitives.json`: the detect job
// (algorithms/jobs/detect_job.hpp) — the `labels` layer and the primitives table as JSON. Its
// options are the job's declared parameters; SIGINT cancels (the scan in progress keeps its old
// labels; exit 130); `--cluster` spreads the scans over MPI workers
// (tools/cli/cluster_command.hpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "algorithms/jobs/detect_job.hpp"
#include "algorithms/labels_layer.hpp"
#include "engine/formats/output_file.hpp"
#include "tools/cli/cluster_command.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/interrupt.hpp"
#include "tools/cli/parameter_options.hpp"

namespace asbuilt::cli {
namespace {

struct DetectCliOptions {
  std::string archive, scan, output, cluster;
  std::shared_ptr<ParameterOptions> parameters;
};

// Each store's result as {"summary", "table"} (the text a cluster job carries to rank 0).
std::string StoreReport(const JobResult& result) {
  return nlohmann::json{{"summary", result.summary}, {"table", result.json}}.dump();
}

// The summaries on stderr and one table of every store's scans.
Status WriteReports(const std::vector<std::string>& reports, OutputFile& out, bool quiet) {
  std::vector<std::string> tables;
  for (const std::string& text : reports) {
    if (text.empty()) continue;
    const nlohmann::json report = nlohmann::json::parse(text, nullptr, false);
    if (report.is_discarded()) return Status::Internal("a worker's detect report does not parse");
    if (!quiet) std::fputs(report.value("summary", "").c_str(), stderr);
    tables.push_back(report.value("table", ""));
  }
  ASBUILT_ASSIGN_OR_RETURN(const std::string table, MergePrimitiveTables(tables));
  ASBUILT_RETURN_IF_ERROR(out.Write(nlohmann::json::parse(table).dump(1) + "\n"));
  return out.Commit();
}

Status RunDetect(const DetectCliOptions& o, Invocation& invocation) {
  const CommonOptions& common = invocation.common;
  JobOptions options;
  options.scan = o.scan;
  options.threads = common.EffectiveThreads();
  options.memory_bytes = common.memory_bytes;
  options.progress = common.progress;
  const ParameterTexts texts = o.parameters->Texts();
  if (!o.cluster.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(const cluster::ClusterSpec spec, cluster::ParseClusterSpec(o.cluster));
    if (spec.kind == cluster::ClusterSpec::Kind::kLocal)
      return LaunchLocalCluster(spec.workers, invocation);
  }
  // The output is opened before the job, so an unwritable path fails at once, not after the whole
  // detection has run and written its labels (and an interrupted run leaves no file); by the
  // process that writes it (rank 0 of a cluster job, before it plans).
  std::unique_ptr<OutputFile> out;
  const auto open = [&out, &o]() -> Status {
    ASBUILT_ASSIGN_OR_RETURN(out, OutputFile::Open(o.output));
    return Status::Ok();
  };
  cluster::ClusterJob job;
  job.prepare = open;
  job.task = "detect";
  job.archive = o.archive;
  job.scan = o.scan;
  job.outputs = {{std::string(kLabelsLayer), LayerKind::kValues}};
  job.progress = common.progress;
  job.work = [options, texts](TileStore& store, const JobStore&, const JobObserver* observer,
                              const std::atomic<bool>* cancel) -> Result<std::string> {
    ASBUILT_ASSIGN_OR_RETURN(const JobResult result,
                             RunJob(store, DetectJobEntry(), texts, options, cancel, observer));
    return StoreReport(result);
  };
  const bool quiet = common.quiet;
  const ClusterFinish finish = [&out, quiet](const std::vector<std::string>& reports) {
    return WriteReports(reports, *out, quiet);
  };
  if (!o.cluster.empty()) return RunClusterCommand(o.cluster, invocation, job, finish);
  ASBUILT_RETURN_IF_ERROR(open());
  ASBUILT_ASSIGN_OR_RETURN(const bool sharded, HasShards(o.archive));
  if (sharded) return RunOverShards(job, finish);
  Result<JobResult> result = Status::Internal("not run");
  {
    const InterruptFlag interrupt;
    result = RunJob(o.archive, DetectJobEntry(), texts, options, interrupt.flag(), nullptr);
  }
  if (!result.ok()) return result.status();
  return finish({StoreReport(*result)});
}

}  // namespace

void AddDetectCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<DetectCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "detect",
      "Detect planes, cylinders, cones, spheres and tori over whole scans (needs 'asbuilt "
      "normals'): layer 'labels' and a primitives table",
      [options, &invocation]() -> Status { return RunDetect(*options, invocation); });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name (default: every scan)");
  command->add_option("-o,--output", options->output, "primitives.json, or - for stdout")
      ->required();
  command->add_option("--cluster", options->cluster,
                      "Detect across workers (tools/cluster/README.md): local:N starts N MPI "
                      "workers on this machine; mpi is one rank of a job started with mpirun. "
                      "Each scan is detected in the store that holds it; rank 0 writes the one "
                      "table");
  options->parameters = ParameterOptions::Add(*command, DetectJobEntry().parameters);
}

}  // namespace asbuilt::cli
