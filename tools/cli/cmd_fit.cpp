// `asbuilt fit ARCHIVE --scan ID (--seed-rect | --seed-pixel | --seed-direction) [--type T]`: the
// fit job (algorithms/jobs/fit_job.hpp) — a base surface fitted to a seed region and grown over
// the mesh or the lattice (seed 000 §4.3, §5.2). Its options are the job's declared parameters;
// `--save-region` and `--json` are the command's own (where the result goes).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "algorithms/jobs/fit_job.hpp"
#include "engine/mesh/region_file.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"
#include "tools/cli/parameter_options.hpp"

namespace asbuilt::cli {
namespace {

struct FitCliOptions {
  std::string archive, scan, save_region;
  bool json = false;
  std::shared_ptr<ParameterOptions> parameters;
};

Status RunFit(const FitCliOptions& o, const CommonOptions& common) {
  const JobEntry& job = FitJobEntry();
  auto values = ParseParameters(job.parameters, o.parameters->Texts());
  if (!values.ok()) return values.status();
  // Read-only, so through the federation: the scan may sit in a shard of a --cluster job.
  ASBUILT_ASSIGN_OR_RETURN(const FederatedScan opened, OpenFederatedScan(o.archive, o.scan));
  // The job's own call, not RunJob: the region it grew is written here when asked.
  ASBUILT_ASSIGN_OR_RETURN(const SeedFit fit,
                           FitSeed(opened.store(), opened.scan(), *values, common.memory_bytes));
  if (!o.save_region.empty())
    ASBUILT_RETURN_IF_ERROR(WriteRegionFile(o.save_region, {fit.scan.id, fit.grown.vertices}));
  const JobResult report = FitReport(fit);
  if (o.json)
    std::printf("%s\n", nlohmann::json::parse(report.json).dump(2).c_str());
  else if (!common.quiet)
    std::fputs(report.summary.c_str(), stdout);
  return Status::Ok();
}

}  // namespace

void AddFitCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<FitCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "fit",
      "Fit a base surface to a seed region and grow it over the mesh (needs 'asbuilt mesh')",
      [options, &invocation]() -> Status { return RunFit(*options, invocation.common); });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name")->required();
  options->parameters = ParameterOptions::Add(*command, FitJobEntry().parameters);
  command->add_option("--save-region", options->save_region,
                      "Write the region's vertices (for export-mesh --region)");
  command->add_flag("--json", options->json, "Print the result as JSON");
}

}  // namespace asbuilt::cli
