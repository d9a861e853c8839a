// `asbuilt detect ARCHIVE [--scan ID] -o primitives.json`: the detect job
// (algorithms/jobs/detect_job.hpp) — the `labels` layer and the primitives table as JSON. Its
// options are the job's declared parameters; SIGINT cancels (the scan in progress keeps its old
// labels; exit 130).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "algorithms/jobs/detect_job.hpp"
#include "engine/formats/output_file.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/interrupt.hpp"
#include "tools/cli/parameter_options.hpp"

namespace asbuilt::cli {
namespace {

struct DetectCliOptions {
  std::string archive, scan, output;
  std::shared_ptr<ParameterOptions> parameters;
};

Status RunDetect(const DetectCliOptions& o, const CommonOptions& common) {
  // The output is opened before the job, so an unwritable path fails at once, not after the whole
  // detection has run and written its labels (and an interrupted run leaves no file).
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<OutputFile> out, OutputFile::Open(o.output));
  JobOptions options;
  options.scan = o.scan;
  options.threads = common.EffectiveThreads();
  options.memory_bytes = common.memory_bytes;
  options.progress = common.progress;
  Result<JobResult> result = Status::Internal("not run");
  {
    const InterruptFlag interrupt;
    result = RunJob(o.archive, DetectJobEntry(), o.parameters->Texts(), options, interrupt.flag(),
                    nullptr);
  }
  if (!result.ok()) return result.status();
  if (!common.quiet) std::fputs(result->summary.c_str(), stderr);
  ASBUILT_RETURN_IF_ERROR(out->Write(nlohmann::json::parse(result->json).dump(1) + "\n"));
  return out->Commit();
}

}  // namespace

void AddDetectCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<DetectCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "detect",
      "Detect planes, cylinders, cones, spheres and tori over whole scans (needs 'asbuilt "
      "normals'): layer 'labels' and a primitives table",
      [options, &invocation]() -> Status { return RunDetect(*options, invocation.common); });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name (default: every scan)");
  command->add_option("-o,--output", options->output, "primitives.json, or - for stdout")
      ->required();
  options->parameters = ParameterOptions::Add(*command, DetectJobEntry().parameters);
}

}  // namespace asbuilt::cli
