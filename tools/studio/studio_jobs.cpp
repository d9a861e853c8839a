#include "tools/studio/studio_jobs.hpp"

#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "engine/run/progress.hpp"
#include "engine/visit/visitor_job.hpp"

namespace asbuilt::studio {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

struct StudioJobs::Job {
  std::uint64_t id = 0;
  std::string name, scan;
  bool writes = false;
  TileStore* store = nullptr;  // the base, or the shard holding the scan of a job that reads
  std::atomic<bool> cancel{false};
  Clock::time_point started = Clock::now();
  std::thread thread;

  // What the observer and the end of the job write and Describe reads.
  mutable std::mutex mutex;
  std::string state = "running";
  ScanInfo current;
  std::size_t index = 0, scans = 0;
  const ProgressReporter* reporter = nullptr;  // between the observer's started and finished
  std::uint64_t done = 0, total = 0;           // the reporter's last, kept after finished
  Clock::time_point ended;
  std::string result, summary, error;
  std::string partial;  // the job's last partial document (a fit's region so far), or empty

  JobObserver Observer() {
    JobObserver observer;
    observer.started = [this](const ScanInfo& at, std::size_t i, std::size_t n,
                              const ProgressReporter& progress) {
      std::lock_guard lock(mutex);
      current = at;
      index = i;
      scans = n;
      reporter = &progress;
      done = total = 0;
    };
    observer.finished = [this](const ScanInfo&) {
      std::lock_guard lock(mutex);
      if (reporter) done = reporter->done(), total = reporter->total();
      reporter = nullptr;
    };
    observer.partial = [this](std::string json_text) {
      std::lock_guard lock(mutex);
      partial = std::move(json_text);
    };
    return observer;
  }

  void End(const Status& status, std::string json_text, std::string lines) {
    std::lock_guard lock(mutex);
    ended = Clock::now();
    if (status.ok()) {
      state = "done";
      result = std::move(json_text);
      summary = std::move(lines);
      if (scans > 0) index = scans - 1, done = total = std::max<std::uint64_t>(total, 1);
    } else {
      state = status.code() == StatusCode::kCancelled ? "cancelled" : "failed";
      error = "[" + std::string(StatusCodeName(status.code())) + "] " + status.message();
    }
  }
};

namespace {

// A visitor job's report as JSON and as the lines `asbuilt smooth|normals|mesh` prints.
std::pair<std::string, std::string> VisitorReport(const VisitorJobReport& report,
                                                  const std::string& visitor,
                                                  const std::string& output) {
  json scans = json::array();
  std::string lines;
  for (const VisitorJobScan& done : report.scans) {
    const VisitorPassStats& stats = done.stats;
    scans.push_back({{"scan", done.scan.id},
                     {"name", done.scan.name},
                     {"output_layer", output},
                     {"tiles", stats.tiles},
                     {"tiles_done_before", stats.tiles_done_before},
                     {"tiles_visited", stats.tiles_visited},
                     {"points_visited", stats.points_visited},
                     {"restarted", stats.restarted},
                     {"seconds", done.seconds}});
    char line[512];
    std::snprintf(line, sizeof line,
                  "scan %u %s: %s -> layer %s: %llu tiles (%llu done before%s), %llu points in "
                  "%.2f s\n",
                  done.scan.id, done.scan.name.c_str(), visitor.c_str(), output.c_str(),
                  static_cast<unsigned long long>(stats.tiles),
                  static_cast<unsigned long long>(stats.tiles_done_before),
                  stats.restarted ? ", started over" : "",
                  static_cast<unsigned long long>(stats.points_visited), done.seconds);
    lines += line;
  }
  return {json{{"scans", std::move(scans)}}.dump(), std::move(lines)};
}

json ParameterNames(std::span<const ParameterSpec> specs) {
  json names = json::array();
  for (const ParameterSpec& spec : specs)
    names.push_back(std::string(spec.name));
  return names;
}

}  // namespace

StudioJobs::StudioJobs(const FederatedArchive& archive, StudioJobOptions options)
    : archive_(archive), options_(std::move(options)) {}

namespace {

// The store `name` runs on: the base of an archive without shards; with shards the store
// holding `scan` for a job that only reads, and a refusal for one that writes.
Result<TileStore*> JobStore(const FederatedArchive& archive, const std::string& archive_path,
                            const std::string& name, const std::string& scan, bool writes) {
  if (archive.shards() == 0) return archive.stores().front().get();
  if (writes) {
    ASBUILT_RETURN_IF_ERROR(archive.RefuseLayerWrites(archive_path, "job " + name));
  }
  if (scan.empty())
    return Status::Unsupported("job " + name + " over every scan of " + archive_path +
                               ", which holds unmerged shards: name a scan, or run `asbuilt "
                               "merge` first");
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive::Located found, archive.FindScan(scan));
  return archive.stores()[found.index].get();
}

}  // namespace

StudioJobs::~StudioJobs() {
  std::vector<std::shared_ptr<Job>> jobs;
  {
    std::lock_guard lock(mutex_);
    for (auto& [id, job] : jobs_)
      jobs.push_back(job);
  }
  for (auto& job : jobs) {
    job->cancel.store(true);
    if (job->thread.joinable()) job->thread.join();
  }
}

Result<std::uint64_t> StudioJobs::Start(const std::string& name, const std::string& scan,
                                        const ParameterTexts& parameters, Refusal* refusal) {
  if (refusal) *refusal = Refusal::kNone;
  // A job of the table, else a visitor; either checked against its declaration now.
  const JobEntry* entry = nullptr;
  std::shared_ptr<const Visitor> visitor;
  if (auto found = FindJob(options_.jobs, name); found.ok()) {
    entry = *found;
    ASBUILT_RETURN_IF_ERROR(ParseParameters(entry->parameters, parameters)
                                .status()
                                .WithContext("job " + std::string(entry->name)));
  } else if (auto visiting = FindVisitor(options_.visitors, name); visiting.ok()) {
    ASBUILT_ASSIGN_OR_RETURN(auto made, MakeVisitor(**visiting, parameters));
    visitor = std::move(made);
  } else {
    return Status::NotFound("no job " + name + " (" + found.status().message() + "; " +
                            visiting.status().message() + ")");
  }
  const bool writes = visitor || entry->writes;
  if (writes && archive_.base().read_only())
    return Status::InvalidArgument("job " + name + " writes the archive: the studio is read-only");
  ASBUILT_ASSIGN_OR_RETURN(TileStore* const store,
                           JobStore(archive_, options_.archive, name, scan, writes));
  ASBUILT_RETURN_IF_ERROR(SelectScans(*store, scan).status());

  auto job = std::make_shared<Job>();
  job->name = name;
  job->scan = scan;
  job->writes = writes;
  job->store = store;
  {
    std::lock_guard lock(mutex_);
    std::size_t running = 0;
    for (const auto& [id, other] : jobs_) {
      std::lock_guard other_lock(other->mutex);
      if (other->state != "running") continue;
      ++running;
      // It would fail on the archive lock at once: say so rather than start it.
      if (writes && other->writes) {
        if (refusal) *refusal = Refusal::kLocked;
        return Status::InvalidArgument("job " + other->name + " (" + std::to_string(id) +
                                       ") is writing to the archive: wait for it or cancel it");
      }
    }
    if (running >= options_.max_running) {
      if (refusal) *refusal = Refusal::kOverloaded;
      return Status::InvalidArgument(std::to_string(running) +
                                     " jobs are running, the studio's limit: wait for one or "
                                     "cancel it");
    }
    job->id = next_id_++;
    jobs_[job->id] = job;
    Forget();
  }
  job->thread = std::thread(
      [this, job, entry, visitor, parameters] { Run(*job, entry, visitor.get(), parameters); });
  return job->id;
}

void StudioJobs::Run(Job& job, const JobEntry* entry, const Visitor* visitor,
                     const ParameterTexts& parameters) {
  const JobObserver observer = job.Observer();
  Status status = Status::Ok();
  std::string result, summary;
  if (entry) {
    JobOptions options;
    options.scan = job.scan;
    options.threads = options_.threads;
    options.memory_bytes = options_.memory_bytes;
    options.progress = ProgressMode::kNone;
    auto ran = RunJob(*job.store, *entry, parameters, options, &job.cancel, &observer);
    if (ran.ok())
      result = std::move(ran->json), summary = std::move(ran->summary);
    else
      status = ran.status();
  } else {
    VisitorJobOptions options;
    options.scan = job.scan;
    options.threads = options_.threads;
    options.memory_bytes = options_.memory_bytes;
    options.progress = ProgressMode::kNone;
    auto ran = RunVisitorJob(*job.store, options, {visitor}, &job.cancel, &observer);
    if (ran.ok())
      std::tie(result, summary) = VisitorReport(*ran, job.name, visitor->output());
    else
      status = ran.status();
  }
  // Whatever it committed before it ended (a cancelled job keeps its finished scans and tiles).
  if (job.writes && options_.written) options_.written();
  job.End(status, std::move(result), std::move(summary));
}

void StudioJobs::Forget() {
  std::size_t finished = 0;
  for (const auto& [id, job] : jobs_) {
    std::lock_guard lock(job->mutex);
    finished += job->state != "running";
  }
  for (auto it = jobs_.begin(); it != jobs_.end() && finished > options_.keep_finished;) {
    std::shared_ptr<Job> job = it->second;
    {
      std::lock_guard lock(job->mutex);
      if (job->state == "running") {
        ++it;
        continue;
      }
    }
    if (job->thread.joinable()) job->thread.join();  // it has ended: only its return is left
    it = jobs_.erase(it);
    --finished;
  }
}

Result<json> StudioJobs::Describe(std::uint64_t id) const {
  std::shared_ptr<Job> job;
  {
    std::lock_guard lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) return Status::NotFound("no job " + std::to_string(id));
    job = it->second;
  }
  std::lock_guard lock(job->mutex);
  const bool running = job->state == "running";
  if (job->reporter) job->done = job->reporter->done(), job->total = job->reporter->total();
  const double seconds =
      std::chrono::duration<double>((running ? Clock::now() : job->ended) - job->started).count();
  json progress = nullptr;
  if (job->scans > 0) {
    const double within =
        job->total > 0 ? std::min(1.0, static_cast<double>(job->done) / job->total) : 0.0;
    progress = {{"scan", job->current.id},
                {"scan_name", job->current.name},
                {"index", job->index},
                {"scans", job->scans},
                {"done", job->done},
                {"total", job->total},
                {"fraction", (static_cast<double>(job->index) + within) / job->scans}};
  }
  json j{{"id", job->id},       {"job", job->name},      {"scan", job->scan},
         {"state", job->state}, {"writes", job->writes}, {"seconds", seconds},
         {"progress", progress}};
  if (!job->partial.empty()) j["partial"] = json::parse(job->partial, nullptr, false);
  if (job->state == "done") {
    j["result"] = json::parse(job->result, nullptr, false);
    j["summary"] = job->summary;
  } else if (!running) {
    j["error"] = job->error;
  }
  return j;
}

json StudioJobs::List() const {
  std::vector<std::uint64_t> ids;
  {
    std::lock_guard lock(mutex_);
    for (const auto& [id, job] : jobs_)
      ids.push_back(id);
  }
  json jobs = json::array();
  for (std::uint64_t id : ids)
    if (auto j = Describe(id); j.ok()) jobs.push_back(std::move(j).value());
  json available = json::array();
  for (const JobEntry& entry : options_.jobs)
    available.push_back({{"name", std::string(entry.name)},
                         {"description", std::string(entry.description)},
                         {"writes", entry.writes},
                         {"parameters", ParameterNames(entry.parameters)}});
  for (const VisitorEntry& entry : options_.visitors)
    available.push_back({{"name", std::string(entry.name)},
                         {"description", std::string(entry.description)},
                         {"writes", true},
                         {"parameters", ParameterNames(entry.parameters)}});
  return {{"jobs", std::move(jobs)}, {"available", std::move(available)}};
}

Status StudioJobs::Cancel(std::uint64_t id) {
  std::lock_guard lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return Status::NotFound("no job " + std::to_string(id));
  it->second->cancel.store(true);
  return Status::Ok();
}

}  // namespace asbuilt::studio
