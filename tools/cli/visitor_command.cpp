#include "tools/cli/visitor_command.hpp"

#include <atomic>
#include <csignal>
#include <cstdio>

#include "algorithms/visitor_table.hpp"
#include "engine/visitor_job.hpp"

namespace asbuilt::cli {
namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void OnVisitorInterrupt(int) {
  g_interrupted.store(true);
}

}  // namespace

Status RunVisitorCommand(const CommonOptions& common, const std::string& archive,
                         const std::string& scan, const std::string& name,
                         const VisitorParameters& parameters) {
  ASBUILT_ASSIGN_OR_RETURN(auto visitor, MakeVisitor(AlgorithmVisitors(), name, parameters));
  VisitorJobOptions options;
  options.archive = archive;
  options.scan = scan;
  options.threads = common.EffectiveThreads();
  options.memory_bytes = common.memory_bytes;
  options.progress = common.progress;
  struct sigaction action {};
  action.sa_handler = OnVisitorInterrupt;
  struct sigaction previous {};
  sigaction(SIGINT, &action, &previous);
  auto report = RunVisitorJob(options, {visitor.get()}, &g_interrupted);
  sigaction(SIGINT, &previous, nullptr);
  if (!report.ok()) return report.status();
  if (common.quiet) return Status::Ok();
  for (const VisitorJobScan& done : report->scans) {
    const VisitorPassStats& stats = done.stats;
    std::printf(
        "scan %u %s: %s -> layer %s: %llu tiles (%llu done before%s), %llu points in "
        "%.2f s (%.2f M points/s)\n",
        done.scan.id, done.scan.name.c_str(), name.c_str(), visitor->output().c_str(),
        static_cast<unsigned long long>(stats.tiles),
        static_cast<unsigned long long>(stats.tiles_done_before),
        stats.restarted ? ", started over" : "",
        static_cast<unsigned long long>(stats.points_visited), done.seconds,
        done.seconds > 0 ? static_cast<double>(stats.points_visited) / done.seconds / 1e6 : 0.0);
  }
  return Status::Ok();
}

}  // namespace asbuilt::cli
