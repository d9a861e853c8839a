#include "tools/cli/visitor_command.hpp"

#include <CLI/CLI.hpp>
#include <cctype>
#include <cstdio>
#include <memory>

#include "algorithms/visitor_table.hpp"
#include "engine/visit/visitor_job.hpp"
#include "tools/cli/interrupt.hpp"
#include "tools/cli/parameter_options.hpp"

namespace asbuilt::cli {
namespace {

struct VisitorCliOptions {
  std::string archive, scan;
  std::shared_ptr<ParameterOptions> parameters;
};

// The command's summary: the entry's description as a sentence, and that it resumes.
std::string Summary(const VisitorEntry& entry) {
  std::string summary(entry.description);
  if (!summary.empty()) summary[0] = static_cast<char>(std::toupper(summary[0]));
  return summary + "; resumes when rerun";
}

}  // namespace

void AddVisitorCommands(CLI::App& app, Invocation& invocation,
                        std::span<const VisitorEntry> table) {
  for (const VisitorEntry& entry : table) {
    auto options = std::make_shared<VisitorCliOptions>();
    CLI::App* command =
        AddCommand(app, invocation, std::string(entry.name).c_str(), Summary(entry).c_str(),
                   [options, &invocation, &entry]() -> Status {
                     return RunVisitorCommand(invocation.common, options->archive, options->scan,
                                              entry, options->parameters->Texts());
                   });
    command->add_option("archive", options->archive, "Archive directory")->required();
    command->add_option("--scan", options->scan, "Scan id or name (default: every scan)");
    options->parameters = ParameterOptions::Add(*command, entry.parameters);
  }
}

void AddAlgorithmVisitorCommands(CLI::App& app, Invocation& invocation) {
  AddVisitorCommands(app, invocation, AlgorithmVisitors());
}

Status RunVisitorCommand(const CommonOptions& common, const std::string& archive,
                         const std::string& scan, const VisitorEntry& entry,
                         const ParameterTexts& texts) {
  ASBUILT_ASSIGN_OR_RETURN(auto visitor, MakeVisitor(entry, texts));
  VisitorJobOptions options;
  options.archive = archive;
  options.scan = scan;
  options.threads = common.EffectiveThreads();
  options.memory_bytes = common.memory_bytes;
  options.progress = common.progress;
  Result<VisitorJobReport> report = Status::Internal("not run");
  {
    const InterruptFlag interrupt;
    report = RunVisitorJob(options, {visitor.get()}, interrupt.flag());
  }
  if (!report.ok()) return report.status();
  if (common.quiet) return Status::Ok();
  for (const VisitorJobScan& done : report->scans) {
    const VisitorPassStats& stats = done.stats;
    std::printf(
        "scan %u %s: %s -> layer %s: %llu tiles (%llu done before%s), %llu points in "
        "%.2f s (%.2f M points/s)\n",
        done.scan.id, done.scan.name.c_str(), std::string(entry.name).c_str(),
        visitor->output().c_str(), static_cast<unsigned long long>(stats.tiles),
        static_cast<unsigned long long>(stats.tiles_done_before),
        stats.restarted ? ", started over" : "",
        static_cast<unsigned long long>(stats.points_visited), done.seconds,
        done.seconds > 0 ? static_cast<double>(stats.points_visited) / done.seconds / 1e6 : 0.0);
  }
  return Status::Ok();
}

}  // namespace asbuilt::cli
