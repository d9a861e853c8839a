// RunMpiJob: a job over the scans of an archive — the visitors (`normals`, `smooth`, `mesh`, ...)
// and `detect` with `--cluster mpi` — on each rank of an MPI job (issue 24). MPI only places
// partitions and collects results: the plan and a worker's part are the library's
// (engine/archive/sharded_job.hpp), the work of a store the command's.
//
// Owns: the job's steps on the ranks and its progress and cancel in one place. Rank 0 plans and
// broadcasts the plan (a failure there ends the job on every rank); each rank runs its stores'
// work on a thread of its own while its main thread — the one that calls MPI — meets the others
// every half second to sum their counts (points done, still running, stop asked): rank 0 prints
// the whole job's scans, points, rate and ETA from those sums on stderr, and a stop asked on any
// rank — SIGINT/SIGTERM to it (mpirun forwards both to every rank), or a failure — raises every
// rank's cancel flag, so every worker stops taking tiles, commits those in flight and returns,
// leaving only committed tiles for a rerun to resume. Then every rank's outcome and reports go to
// rank 0; the job's status is the first real failure (named by its worker), else kCancelled when
// it was stopped. A job with row bands ends with rank 0's fold of them (its report last).
// Thread-safety: the thread that made the session, once per process.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/archive/sharded_job.hpp"
#include "engine/jobs/job_progress.hpp"
#include "tools/cluster/mpi_session.hpp"

namespace asbuilt::cluster {

// One store's work on a rank's job thread: its report (text rank 0 collects). Progress goes to
// `observer`, which the job must hand its per-scan reporters (visitor jobs and RunJob do); one
// process running the same work alone passes none (its bars go to stderr).
using ClusterStoreWork = std::function<Result<std::string>(TileStore& store, const JobStore& which,
                                                           const JobObserver* observer,
                                                           const std::atomic<bool>* cancel)>;

// One row band's work (engine/archive/sharded_job.hpp): the scan read from `home`, the band's
// tiles written into `band_store`; its report as ClusterStoreWork's.
using ClusterBandWork = std::function<Result<std::string>(
    const TileStore& home, TileStore& band_store, const JobBand& which, const JobObserver* observer,
    const std::atomic<bool>* cancel)>;

struct ClusterJob {
  std::string task;  // what progress calls it: "smooth", "detect"
  std::string archive, scan;
  std::vector<OutputLayer> outputs;
  ProgressMode progress = ProgressMode::kAuto;
  ClusterStoreWork work;
  // Tile-local jobs (the visitors) give it: a scan holding more than a worker's share of the
  // points is split into row bands, each run by this, and rank 0 folds the bands into their
  // scans' stores (engine/archive/band_fold.hpp) once every worker is done. Empty: scans only.
  ClusterBandWork band;
  std::uint64_t memory_bytes = 1ull << 30;  // the fold's writer queue
  // Run by rank 0 alone before it plans (e.g. opening the output it will write); a failure ends
  // the job on every rank.
  std::function<Status()> prepare;
};

struct ClusterJobReport {
  ShardedJobPlan plan;
  std::vector<std::string> reports;  // rank 0: each store's, then each band's, in plan order
  std::uint64_t mpi_bytes = 0;       // rank 0: payload bytes every rank handed MPI
  std::uint64_t rounds = 0;          // progress rounds the ranks met in
  double seconds = 0;
};

// `signal`: this process's SIGINT/SIGTERM flag. Rank 0 returns the job's status; the others
// return Ok with an empty report (their failures reach rank 0).
Result<ClusterJobReport> RunMpiJob(const MpiSession& session, const ClusterJob& job,
                                   const std::atomic<bool>* signal);

}  // namespace asbuilt::cluster
