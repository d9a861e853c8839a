#include "tools/cluster/cluster_job.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "engine/archive/band_fold.hpp"
#include "tools/cluster/rank_outcome.hpp"

namespace asbuilt::cluster {
namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kRound = std::chrono::milliseconds(500);
constexpr auto kTextEvery = std::chrono::seconds(2);

// What a rank's job has done, from the per-scan reporters its observer is handed: the points of
// finished scans, and of the scan under way its share of tiles done.
class Tracker {
 public:
  // `weight`: the share of a scan one started-to-finished counts for (a band's 1 / bands).
  JobObserver Observer(double weight = 1.0) {
    JobObserver observer;
    observer.started = [this](const ScanInfo& scan, std::size_t, std::size_t,
                              const ProgressReporter& reporter) {
      const std::lock_guard lock(mutex_);
      current_ = &reporter;
      current_points_ = scan.stats.points;
    };
    observer.finished = [this, weight](const ScanInfo&) {
      const std::lock_guard lock(mutex_);
      finished_ += ShareLocked();
      scans_ += weight;
      current_ = nullptr;
    };
    return observer;
  }
  std::uint64_t points() {
    const std::lock_guard lock(mutex_);
    return static_cast<std::uint64_t>(finished_ + (current_ ? ShareLocked() : 0.0));
  }
  // Scans finished in kScanParts of a scan: a band's share stays a fraction until the ranks'
  // sums add up (truncating per rank lost a scan split over ranks from the count).
  std::uint64_t scan_parts() {
    const std::lock_guard lock(mutex_);
    return static_cast<std::uint64_t>(scans_ * double(kScanParts));
  }
  static constexpr std::uint64_t kScanParts = 1'000'000'000;

 private:
  double ShareLocked() const {
    if (!current_) return 0;
    const std::uint64_t total = current_->total();
    const double part = total == 0 ? 1.0 : std::min(1.0, double(current_->done()) / double(total));
    return part * double(current_points_);
  }
  std::mutex mutex_;
  const ProgressReporter* current_ = nullptr;
  std::uint64_t current_points_ = 0;
  double finished_ = 0, scans_ = 0;
};

// The sums of one round: points done, ranks still running, ranks asking to stop, scans done.
enum Sum : std::size_t { kPoints, kRunning, kStop, kScans, kSums };

// Whole scans in a sum of Tracker::scan_parts: each band's share is rounded down by under one
// part, which the plan's band count makes good.
std::uint64_t ScansDone(const ShardedJobPlan& plan, std::uint64_t parts) {
  return (parts + plan.bands.size()) / Tracker::kScanParts;
}

void PrintProgress(const ClusterJob& job, const ShardedJobPlan& plan, int workers,
                   const std::vector<std::uint64_t>& sums, double seconds, bool last) {
  const std::uint64_t scans_done = ScansDone(plan, sums[kScans]);
  const double done = double(sums[kPoints]), total = double(plan.points());
  const double rate = seconds > 0 ? done / seconds : 0;
  const double eta = rate > 0 ? std::max(0.0, total - done) / rate : -1;
  if (job.progress == ProgressMode::kJson) {
    const nlohmann::json line{{"task", job.task},
                              {"workers", workers},
                              {"scans_done", scans_done},
                              {"scans", plan.scans()},
                              {"points_done", sums[kPoints]},
                              {"points", plan.points()},
                              {"points_per_s", rate},
                              {"eta_s", eta},
                              {"done", last}};
    std::fprintf(stderr, "%s\n", line.dump().c_str());
    return;
  }
  char tail[64];
  if (last)
    std::snprintf(tail, sizeof tail, "done in %.1f s", seconds);
  else if (eta < 0)
    std::snprintf(tail, sizeof tail, "ETA unknown");
  else
    std::snprintf(tail, sizeof tail, "ETA %.0f s", eta);
  std::fprintf(stderr,
               "%s: %llu of %zu scan(s), %.2f of %.2f M points (%.0f %%) on %d worker(s), "
               "%.2f M points/s, %s\n",
               job.task.c_str(), static_cast<unsigned long long>(scans_done), plan.scans(),
               done / 1e6, total / 1e6, total > 0 ? 100 * done / total : 100.0, workers, rate / 1e6,
               tail);
}

// Rank 0's plan on every rank; a failure to plan ends the job everywhere.
Result<ShardedJobPlan> SharePlan(const MpiSession& session, const ClusterJob& job) {
  std::string text;
  if (session.rank() == 0) {
    if (job.prepare)
      if (Status prepared = job.prepare(); !prepared.ok())
        return DecodeOutcome(session.Broadcast(EncodeOutcome(prepared))).status;
    auto plan = PlanShardedJob(job.archive, job.scan, job.outputs,
                               static_cast<std::uint32_t>(session.size()), bool(job.band));
    text = plan.ok() ? EncodeOutcome(Status::Ok(), EncodeJobPlan(*plan))
                     : EncodeOutcome(plan.status());
  }
  const RankOutcome shared = DecodeOutcome(session.Broadcast(text));
  if (!shared.status.ok()) return shared.status;
  return DecodeJobPlan(shared.rest);
}

// "<store index> <length>\n<report>" for each store a rank ran, and back.
std::string EncodeReports(const std::vector<std::pair<std::size_t, std::string>>& reports) {
  std::string text;
  for (const auto& [index, report] : reports)
    text += std::to_string(index) + " " + std::to_string(report.size()) + "\n" + report;
  return text;
}
void DecodeReports(const std::string& text, std::vector<std::string>& into) {
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t line = text.find('\n', at);
    if (line == std::string::npos) return;
    std::size_t index = 0, length = 0;
    if (std::sscanf(text.substr(at, line - at).c_str(), "%zu %zu", &index, &length) != 2) return;
    if (index < into.size()) into[index] = text.substr(line + 1, length);
    at = line + 1 + length;
  }
}

}  // namespace

Result<ClusterJobReport> RunMpiJob(const MpiSession& session, const ClusterJob& job,
                                   const std::atomic<bool>* signal) {
  const auto start = Clock::now();
  auto planned = SharePlan(session, job);
  if (!planned.ok()) {
    if (session.rank() != 0) return ClusterJobReport{};
    return planned.status();
  }
  ClusterJobReport report;
  report.plan = std::move(planned).value();
  const ShardedJobPlan& plan = report.plan;

  Tracker tracker;
  const JobObserver observer = tracker.Observer();
  std::vector<JobObserver> band_observers;  // a band counts as its share of its scan
  for (const JobBand& band : plan.bands)
    band_observers.push_back(tracker.Observer(
        1.0 / double(std::count_if(plan.bands.begin(), plan.bands.end(),
                                   [&](const JobBand& b) { return b.scan == band.scan; }))));
  std::atomic<bool> cancel{false}, running{true};
  Status local;
  std::vector<std::pair<std::size_t, std::string>> reports;
  std::thread worker([&] {
    local = RunWorkerStores(
        plan, static_cast<std::uint32_t>(session.rank()),
        [&](TileStore& store, const JobStore& which) -> Status {
          ASBUILT_ASSIGN_OR_RETURN(std::string text, job.work(store, which, &observer, &cancel));
          reports.emplace_back(static_cast<std::size_t>(&which - plan.stores.data()),
                               std::move(text));
          return Status::Ok();
        },
        [&](const TileStore& home, TileStore& band_store, const JobBand& which) -> Status {
          const auto index = static_cast<std::size_t>(&which - plan.bands.data());
          ASBUILT_ASSIGN_OR_RETURN(
              std::string text, job.band(home, band_store, which, &band_observers[index], &cancel));
          reports.emplace_back(plan.stores.size() + index, std::move(text));
          return Status::Ok();
        });
    running.store(false, std::memory_order_release);
  });

  auto last_text = start;
  for (;;) {
    const auto round_end = Clock::now() + kRound;
    while (running.load(std::memory_order_acquire) && Clock::now() < round_end)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    const bool ended = !running.load(std::memory_order_acquire);
    const bool stop = (signal && signal->load()) || (ended && !local.ok());
    std::vector<std::uint64_t> sums(kSums, 0);
    sums[kPoints] = tracker.points();
    sums[kRunning] = ended ? 0 : 1;
    sums[kStop] = stop ? 1 : 0;
    sums[kScans] = tracker.scan_parts();
    session.SumAllAsleep(sums);
    ++report.rounds;
    if (sums[kStop] > 0) cancel.store(true);
    const auto now = Clock::now();
    const double seconds = std::chrono::duration<double>(now - start).count();
    const bool last = sums[kRunning] == 0;
    if (session.rank() == 0 && job.progress != ProgressMode::kNone &&
        (last || job.progress == ProgressMode::kJson || now - last_text >= kTextEvery)) {
      PrintProgress(job, plan, session.size(), sums, seconds, last);
      last_text = now;
    }
    if (last) break;
  }
  worker.join();

  std::vector<RankOutcome> outcomes;
  for (const std::string& text : session.Gather(EncodeOutcome(local, EncodeReports(reports))))
    outcomes.push_back(DecodeOutcome(text));
  std::vector<std::uint64_t> bytes = {session.bytes_sent()};
  session.SumAll(bytes);
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (session.rank() != 0) return ClusterJobReport{};
  report.mpi_bytes = bytes[0];
  report.reports.assign(plan.stores.size() + plan.bands.size(), {});
  for (const RankOutcome& outcome : outcomes)
    DecodeReports(outcome.rest, report.reports);
  ASBUILT_RETURN_IF_ERROR(FirstFailure(outcomes, true));
  if (!plan.bands.empty()) {
    const auto fold_start = Clock::now();
    ASBUILT_ASSIGN_OR_RETURN(const BandFoldReport fold, FoldBands(plan, job.memory_bytes));
    char seconds[32];
    std::snprintf(seconds, sizeof seconds, "%.2f",
                  std::chrono::duration<double>(Clock::now() - fold_start).count());
    report.reports.push_back(std::to_string(plan.bands.size()) + " row band(s) of " +
                             std::to_string(fold.scans) + " scan(s) folded into their stores: " +
                             std::to_string(fold.tiles) + " tile(s) copied in " + seconds + " s\n");
    report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  }
  return report;
}

}  // namespace asbuilt::cluster
