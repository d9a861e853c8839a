// Job: a whole piece of work over an archive (detect primitives, fit a seeded surface; later
// modelling, registration) that the CLI and the query server both run as one library call.
//
// Owns: the shape of a job table entry (name, description, whether it writes, its declared
// parameters, its function), what a job's function is given (JobContext) and returns
// (JobResult: a JSON document and a summary for people), and RunJob: the parameters validated
// against the declaration, the archive lock for jobs that write, cancel and progress handed
// through. The table itself lives with the jobs (algorithms/jobs/job_table.hpp): the engine may
// not depend on algorithms, so whoever runs jobs (the CLI, `asbuilt serve`) passes it in, as
// with the visitor table. Adding a job is one entry in that table.
// Resume: a job decides. Detection is one global pass and reruns from scratch; visitor jobs
// (engine/visit/visitor_job.hpp) resume tile by tile.
// Thread-safety: tables are immutable; RunJob runs on the calling thread, one writing job per
// archive at a time (the archive lock, across processes).
#pragma once

#include <atomic>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/jobs/job_progress.hpp"
#include "engine/jobs/parameters.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// How a job runs, chosen by whoever runs it (not by its parameters).
struct JobOptions {
  std::string scan;  // id or name; empty: every scan (a job may require one)
  unsigned threads = 2;
  std::uint64_t memory_bytes = 1ull << 30;
  ProgressMode progress = ProgressMode::kAuto;  // of the bars on stderr, without an observer
};

// What a job's function is given. `store` is writable when the job's entry says it writes.
struct JobContext {
  TileStore& store;
  const JobOptions& options;
  const ParameterValues& parameters;
  const std::atomic<bool>* cancel;  // poll with CancelRequested; may be nullptr
  const JobObserver* observer;      // nullptr: progress bars on stderr (options.progress)
};

struct JobResult {
  std::string json;     // the result document, JSON text (what `-o` files and API clients get)
  std::string summary;  // for a person: lines of text, each ending in '\n'
};

// Expected failures are returned; kCancelled once `cancel` is raised (what was committed stays).
using JobFunction = Result<JobResult> (*)(const JobContext& context);

struct JobEntry {
  std::string_view name;
  std::string_view description;
  bool writes = false;  // holds the archive lock; the query server runs it for writers only
  std::span<const ParameterSpec> parameters;
  JobFunction run = nullptr;
};

// The entry called `name`; kNotFound lists the names of the table.
Result<const JobEntry*> FindJob(std::span<const JobEntry> table, std::string_view name);

// The scans `scan` names in `store` (id or name; empty: all of them); kNotFound for an unknown
// scan or an archive without scans.
Result<std::vector<ScanInfo>> SelectScans(const TileStore& store, const std::string& scan);

// Validates `texts` against the job's declaration (kInvalidArgument naming the parameter and
// what it accepts), takes the archive lock when the job writes (kInvalidArgument naming the
// holder; kInvalidArgument too when `store` is read-only) and runs it.
Result<JobResult> RunJob(TileStore& store, const JobEntry& job, const ParameterTexts& texts,
                         const JobOptions& options, const std::atomic<bool>* cancel,
                         const JobObserver* observer);

// The same on the archive directory `archive`, opened for the job (read-only unless it writes).
Result<JobResult> RunJob(const std::string& archive, const JobEntry& job,
                         const ParameterTexts& texts, const JobOptions& options,
                         const std::atomic<bool>* cancel, const JobObserver* observer);

}  // namespace asbuilt
