#include "engine/visitor_job.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>

namespace asbuilt {
namespace {

class VisitorLock {
 public:
  ~VisitorLock() {
    if (fd_ >= 0) ::close(fd_);  // closing releases the flock
  }
  Status Acquire(const std::string& archive) {
    const std::string path = archive + "/visitors.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) return Status::IoError(path + ": " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0)
      return Status::InvalidArgument(archive + ": another visitor job is writing to this archive");
    return Status::Ok();
  }

 private:
  int fd_ = -1;
};

}  // namespace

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
  VisitorLock lock;
  ASBUILT_RETURN_IF_ERROR(lock.Acquire(archive));
  ASBUILT_ASSIGN_OR_RETURN(std::vector<ScanInfo> scans, ReadScans(store));
  if (!options.scan.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(ScanInfo chosen, FindScan(scans, options.scan));
    scans = {chosen};
  }
  if (scans.empty()) return Status::NotFound(archive + ": holds no scan");
  std::string task;
  for (const Visitor* visitor : visitors)
    task += (task.empty() ? "" : "+") + visitor->name();
  VisitorJobReport report;
  for (std::size_t index = 0; index < scans.size(); ++index) {
    const ScanInfo& scan = scans[index];
    ProgressReporter progress(task + " scan " + std::to_string(scan.id), 0, "tiles",
                              observer ? ProgressMode::kNone : options.progress, stderr, "points");
    if (observer && observer->started) observer->started(scan, index, scans.size(), progress);
    SchedulerOptions scheduler;
    scheduler.threads = options.threads;
    scheduler.memory_bytes = options.memory_bytes;
    scheduler.max_tiles_in_flight = options.max_tiles_in_flight;
    scheduler.progress = &progress;
    scheduler.cancel = cancel;
    const auto started = std::chrono::steady_clock::now();
    auto stats = RunVisitors(store, scan, visitors, scheduler);
    if (observer && observer->finished) observer->finished(scan);
    progress.Finish();
    if (!stats.ok()) return stats.status();
    report.scans.push_back(
        {scan, *stats,
         std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()});
  }
  return report;
}

}  // namespace asbuilt
