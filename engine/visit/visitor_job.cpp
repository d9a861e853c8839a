#include "engine/visit/visitor_job.hpp"

#include <chrono>

#include "engine/jobs/job.hpp"
#include "engine/run/archive_lock.hpp"

namespace asbuilt {

Result<VisitorJobReport> RunVisitorJob(const VisitorJobOptions& options,
                                       const std::vector<const Visitor*>& visitors,
                                       const std::atomic<bool>* cancel) {
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(options.archive, StoreOptions{}));
  return RunVisitorJob(*store, options, visitors, cancel, nullptr);
}

Result<VisitorJobReport> RunVisitorJob(TileStore& store, const VisitorJobOptions& options,
                                       const std::vector<const Visitor*>& visitors,
                                       const std::atomic<bool>* cancel,
                                       const VisitorJobObserver* observer) {
  const std::string& archive = store.directory();
  std::string task;
  for (const Visitor* visitor : visitors)
    task += (task.empty() ? "" : "+") + visitor->name();
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock, ArchiveLock::Acquire(archive, task));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, SelectScans(store, options.scan));
  VisitorJobReport report;
  for (std::size_t index = 0; index < scans.size(); ++index) {
    const ScanInfo& scan = scans[index];
    ScanProgress progress(observer, options.progress, task, scan, index, scans.size(), 0, "points");
    SchedulerOptions scheduler;
    scheduler.threads = options.threads;
    scheduler.memory_bytes = options.memory_bytes;
    scheduler.max_tiles_in_flight = options.max_tiles_in_flight;
    scheduler.progress = &progress.reporter();
    scheduler.cancel = cancel;
    const auto started = std::chrono::steady_clock::now();
    auto stats = RunVisitors(store, scan, visitors, scheduler);
    progress.Finish();
    if (!stats.ok()) return stats.status();
    report.scans.push_back(
        {scan, *stats,
         std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()});
  }
  return report;
}

}  // namespace asbuilt
