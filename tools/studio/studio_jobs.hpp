// StudioJobs: the long jobs the page starts — a job of the job table (detect, model_auto, fit)
// or a visitor job (smooth, normals, mesh) — each on a thread of its own, run by the function the
// CLI runs (RunJob with the table's entry, RunVisitorJob with the visitor MakeVisitor builds, as
// `asbuilt serve`'s runJob and runVisitor do), watched by polling and cancelled on request.
//
// Owns: the jobs started (id, what, state), their progress (the scan being worked and its
// reporter's done/total, read through the JobObserver every job tells), cancel (the job's flag,
// which it polls: finished work stays committed, as after SIGINT), the result (the job's JSON and
// summary, or a visitor job's per-scan report), and how many run at once. A job that writes
// takes the archive lock as the CLI does, so a second one (or an edit) meanwhile is refused
// naming the holder; on an archive with unmerged shards only jobs that read run. `written` is
// called after a job that may have written ends, so the caller drops what it cached of the
// archive's layers. Not owned: who may start one (the server's token), the routes
// (studio_job_routes.hpp). Thread-safety: every member function may be called from many threads at
// once; the destructor cancels the jobs still running and waits for them.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json_fwd.hpp>
#include <span>
#include <string>

#include "engine/archive/archive_federation.hpp"
#include "engine/jobs/job.hpp"
#include "engine/visit/visitor_registry.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt::studio {

struct StudioJobOptions {
  std::string archive;                     // the path as given, for messages
  std::span<const JobEntry> jobs;          // AlgorithmJobs()
  std::span<const VisitorEntry> visitors;  // AlgorithmVisitors()
  unsigned threads = 2;
  std::uint64_t memory_bytes = 1ull << 30;  // of one job
  std::size_t max_running = 2;              // past it, Start refuses (kUnsupported → 503)
  std::size_t keep_finished = 16;           // the oldest finished jobs are forgotten past it
  std::function<void()> written;            // after a job that writes has ended
};

class StudioJobs {
 public:
  // `archive`: the studio's (its base writable or not, an unmerged --cluster job's shards
  // read-only). On an archive with shards a job that writes is refused (RefuseLayerWrites: run
  // `merge`) and a job that only reads runs on the store holding its scan.
  StudioJobs(const FederatedArchive& archive, StudioJobOptions options);
  ~StudioJobs();
  StudioJobs(const StudioJobs&) = delete;
  StudioJobs& operator=(const StudioJobs&) = delete;

  // Starts job `name` on `scan` (id or name; empty: every scan) with `parameters`, checked
  // against its declaration first (kInvalidArgument naming the parameter; kNotFound listing the
  // names of both tables); kInvalidArgument for a job that writes on a read-only store, and
  // with `*refusal` saying why when a job that writes runs and this one writes too (kLocked) or
  // max_running jobs run (kOverloaded).
  enum class Refusal { kNone, kLocked, kOverloaded };
  Result<std::uint64_t> Start(const std::string& name, const std::string& scan,
                              const ParameterTexts& parameters, Refusal* refusal = nullptr);

  // One job as JSON: {"id", "job", "scan", "state": running|done|failed|cancelled, "seconds",
  // "progress": {"scan", "index", "scans", "done", "total", "fraction"}, "partial" (what the job
  // told it has so far: the fit's {"scan", "region"} as it grows), and when ended "result" (the
  // job's JSON document), "summary" or "error"}. kNotFound for an unknown id.
  Result<nlohmann::json> Describe(std::uint64_t id) const;
  // Every job known, oldest first, and the jobs that can be started (name, description, writes,
  // parameters' names).
  nlohmann::json List() const;
  // Raises the job's cancel flag (a job that has ended is left as it is). kNotFound.
  Status Cancel(std::uint64_t id);

  struct Job;  // studio_jobs.cpp

 private:
  // The job's body, on its thread: `entry`'s function or `visitor`'s pass, then its end.
  void Run(Job& job, const JobEntry* entry, const Visitor* visitor,
           const ParameterTexts& parameters);
  // Forgets the oldest finished jobs past keep_finished. REQUIRES: mutex_ held.
  void Forget();

  const FederatedArchive& archive_;
  StudioJobOptions options_;
  mutable std::mutex mutex_;
  std::uint64_t next_id_ = 1;
  std::map<std::uint64_t, std::shared_ptr<Job>> jobs_;
};

}  // namespace asbuilt::studio
