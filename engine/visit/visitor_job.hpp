// RunVisitorJob: what `asbuilt smooth|normals ARCHIVE [--scan ID]` does — open the archive, take
// the archive lock, and run the visitors (fused) over each chosen scan with the scheduler.
//
// Owns: the archive-level policy around RunVisitors: one writing job per archive at a time (the
// ArchiveLock, engine/run/archive_lock.hpp), the scan selection, one progress bar per scan, and the
// report. Thread-safety: one call per archive at a time (enforced across processes).
#pragma once

#include <atomic>
#include <string>
#include <vector>

#include "engine/jobs/job_progress.hpp"
#include "engine/visit/scheduler.hpp"

namespace asbuilt {

struct VisitorJobOptions {
  std::string archive;
  std::string scan;                     // id or name; empty = every scan
  std::vector<std::uint32_t> scan_ids;  // when not empty: these scans alone (`scan` ignored)
  unsigned threads = 2;
  std::uint64_t memory_bytes = 1ull << 30;
  std::size_t max_tiles_in_flight = 0;
  ProgressMode progress = ProgressMode::kAuto;
};

struct VisitorJobScan {
  ScanInfo scan;
  VisitorPassStats stats;
  double seconds = 0;
  std::uint32_t row_begin = 0, row_end = 0;  // a row band's tile rows (row_end 0: the whole scan)
};

struct VisitorJobReport {
  std::vector<VisitorJobScan> scans;
};

// kNotFound for a missing archive or scan; otherwise RunVisitors' failures, the first one ending
// the job (scans finished before it stay committed). kCancelled when `cancel` turned true.
Result<VisitorJobReport> RunVisitorJob(const VisitorJobOptions& options,
                                       const std::vector<const Visitor*>& visitors,
                                       const std::atomic<bool>* cancel);

// Told when a scan of a job starts (with the reporter its pass advances, readable from any
// thread until the matching `finished` call) and when it ends: what every job tells.
using VisitorJobObserver = JobObserver;

// The same on an archive this process already holds open (LMDB allows one environment per
// archive and process: the query server runs jobs on its own store). `options.archive` is
// ignored (the store's directory is used); with an observer, progress goes to it and not to
// stderr. REQUIRES: `store` is writable.
Result<VisitorJobReport> RunVisitorJob(TileStore& store, const VisitorJobOptions& options,
                                       const std::vector<const Visitor*>& visitors,
                                       const std::atomic<bool>* cancel,
                                       const VisitorJobObserver* observer);

// A row band of scan `scan_id` (engine/archive/sharded_job.hpp): tile rows [row_begin, row_end)
// visited reading the scan, its halo and inputs from `home`, their outputs and job records
// written into `band_store` under its archive lock; `band_points` is what progress counts the
// band as. Nothing is visited when `home` already holds every output complete for this job
// (a banded job run again after it ended): the report then counts the band's tiles as done.
Result<VisitorJobScan> RunVisitorBand(const TileStore& home, TileStore& band_store,
                                      std::uint32_t scan_id, std::uint32_t row_begin,
                                      std::uint32_t row_end, std::uint64_t band_points,
                                      const VisitorJobOptions& options,
                                      const std::vector<const Visitor*>& visitors,
                                      const std::atomic<bool>* cancel,
                                      const VisitorJobObserver* observer);

}  // namespace asbuilt
