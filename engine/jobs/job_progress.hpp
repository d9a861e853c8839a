// Progress of a job, scan by scan: on stderr for a person at the CLI, or to an observer (the
// query server, which forwards it to its client).
//
// Owns: JobObserver (told when a job starts and ends a scan, with the reporter its work
// advances, and of what a job has so far where it tells that) and ScanProgress, the one way jobs
// and visitor jobs report a scan: a ProgressReporter that draws on stderr when nobody observes, and
// is silent and announced to the observer when somebody does. Thread-safety: a ScanProgress belongs
// to the job's thread; its reporter may be advanced from any thread and read by the observer from
// any thread until `finished` is called.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "engine/run/progress.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt {

struct JobObserver {
  std::function<void(const ScanInfo& scan, std::size_t index, std::size_t scans,
                     const ProgressReporter& progress)>
      started;
  std::function<void(const ScanInfo& scan)> finished;
  // What a job has so far, as a JSON document of its own (the fit's region as it grows,
  // algorithms/growth/region_trace.hpp), told now and then while it runs; the last one stands.
  // Unset: the job need not make it.
  std::function<void(std::string json)> partial;
};

class ScanProgress {
 public:
  // Progress of scan `index` of `scans`, titled "TASK scan ID", of `total` tiles (0: unknown);
  // `rate_unit` as ProgressReporter's. With an observer the bar is off and `started` is called.
  ScanProgress(const JobObserver* observer, ProgressMode mode, const std::string& task,
               const ScanInfo& scan, std::size_t index, std::size_t scans, std::uint64_t total,
               std::string rate_unit = "");
  ~ScanProgress();  // Finish()
  ScanProgress(const ScanProgress&) = delete;
  ScanProgress& operator=(const ScanProgress&) = delete;

  ProgressReporter& reporter() { return reporter_; }
  // Tells the observer the scan is over, then finishes the bar. Later calls do nothing.
  void Finish();

 private:
  const JobObserver* observer_;
  ScanInfo scan_;
  ProgressReporter reporter_;
  bool finished_ = false;
};

}  // namespace asbuilt
