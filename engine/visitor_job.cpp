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
  VisitorLock lock;
  ASBUILT_RETURN_IF_ERROR(lock.Acquire(options.archive));
  std::vector<ScanInfo> scans;
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(scans, ReadScans(snapshot));
  }
  if (!options.scan.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(ScanInfo chosen, FindScan(scans, options.scan));
    scans = {chosen};
  }
  if (scans.empty()) return Status::NotFound(options.archive + ": holds no scan");
  std::string task;
  for (const Visitor* visitor : visitors)
    task += (task.empty() ? "" : "+") + visitor->name();
  VisitorJobReport report;
  for (const ScanInfo& scan : scans) {
    ProgressReporter progress(task + " scan " + std::to_string(scan.id), 0, "tiles",
                              options.progress, stderr, "points");
    SchedulerOptions scheduler;
    scheduler.threads = options.threads;
    scheduler.memory_bytes = options.memory_bytes;
    scheduler.max_tiles_in_flight = options.max_tiles_in_flight;
    scheduler.progress = &progress;
    scheduler.cancel = cancel;
    const auto started = std::chrono::steady_clock::now();
    auto stats = RunVisitors(*store, scan, visitors, scheduler);
    progress.Finish();
    if (!stats.ok()) return stats.status();
    report.scans.push_back(
        {scan, *stats,
         std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()});
  }
  return report;
}

}  // namespace asbuilt
