#include "engine/api/job_runner.hpp"

// GCC 12 reports false maybe-uninitialized warnings when kj's Maybe moves a value holding a
// std::string (as GCC bug 105651 for -Wrestrict).
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <mutex>

#include "engine/api/call_support.hpp"

namespace asbuilt::api {
namespace {

struct JobProgress {
  bool running = false;
  std::uint32_t scan = 0, index = 0, scans = 0;
  std::uint64_t done = 0, total = 0, points = 0;
  bool operator==(const JobProgress&) const = default;
};

struct Done {};

// What the job's thread and the event loop share.
struct JobState {
  std::atomic<bool> cancel{false};
  std::mutex mutex;
  const ProgressReporter* reporter = nullptr;  // the running scan's, while it runs
  JobProgress progress;
  kj::Own<kj::CrossThreadPromiseFulfiller<Answer<Done>>> done;

  JobProgress Read() {
    std::lock_guard lock(mutex);
    JobProgress now = progress;
    if (reporter) {
      now.done = reporter->done();
      now.total = reporter->total();
      now.points = reporter->rate_items();
    }
    return now;
  }

  // The observer the job reports its scans to: it points the progress at the running scan's
  // reporter, and keeps the last figures of a scan once it ends.
  JobObserver Observer() {
    JobObserver observer;
    observer.started = [this](const ScanInfo& scan, std::size_t index, std::size_t scans,
                              const ProgressReporter& reporter_of_scan) {
      std::lock_guard lock(mutex);
      reporter = &reporter_of_scan;
      progress = {
          true, scan.id, static_cast<std::uint32_t>(index), static_cast<std::uint32_t>(scans), 0,
          0,    0};
    };
    observer.finished = [this](const ScanInfo&) {
      std::lock_guard lock(mutex);
      if (reporter) {
        progress.done = reporter->done();
        progress.total = reporter->total();
        progress.points = reporter->rate_items();
      }
      reporter = nullptr;
    };
    return observer;
  }
};

// Sends the job's progress about every 250 ms while it changes; never resolves by itself.
kj::Promise<void> ReportProgress(std::shared_ptr<JobState> state, wire::ProgressSink::Client sink,
                                 kj::Timer& timer, JobProgress last) {
  return timer.afterDelay(250 * kj::MILLISECONDS)
      .then([state = std::move(state), sink = kj::mv(sink), &timer, last]() mutable {
        const JobProgress now = state->Read();
        kj::Promise<void> sent = kj::READY_NOW;
        if (now.running && now != last) {
          auto request = sink.updateRequest();
          auto p = request.initProgress();
          p.setScan(now.scan);
          p.setScanIndex(now.index);
          p.setScans(now.scans);
          p.setTilesDone(now.done);
          p.setTilesTotal(now.total);
          p.setPoints(now.points);
          sent = request.send().ignoreResult();
        }
        return sent.then([state = std::move(state), sink = kj::mv(sink), &timer, now]() mutable {
          return ReportProgress(std::move(state), kj::mv(sink), timer, now);
        });
      });
}

// The body's Status, or an Internal one for what it threw (a bug, or memory exhausted).
Status RunBody(const JobBody& body, JobState& state) {
  try {
    return body(state.cancel, state.Observer());
  } catch (const std::exception& e) {
    return Status::Internal(std::string("job: ") + e.what());
  }
}

}  // namespace

kj::Promise<void> RunAsJob(ServerCore& core, kj::Timer& timer, wire::ProgressSink::Client sink,
                           JobBody body) {
  auto state = std::make_shared<JobState>();
  auto paf = kj::newPromiseAndCrossThreadFulfiller<Answer<Done>>();
  state->done = kj::mv(paf.fulfiller);
  core.jobs.Start([state, body = std::move(body)](const std::function<void()>& ended) {
    const Status status = RunBody(body, *state);
    ended();
    state->done->fulfill(status.ok() ? Answer<Done>(Done{}) : Answer<Done>(status));
  });
  auto finished = paf.promise.fork();
  // A client that stops taking progress cancels the job; the call ends once the job has.
  auto progress =
      ReportProgress(state, kj::mv(sink), timer, {})
          .then(
              []() -> kj::Promise<Answer<Done>> {
                Fail(kj::Exception::Type::FAILED, "internal", "progress ended early");
              },
              [state, ended = finished.addBranch()](kj::Exception&& error) mutable {
                state->cancel.store(true);
                return ended.then([error = kj::mv(error)](Answer<Done>&&) mutable -> Answer<Done> {
                  kj::throwFatalException(kj::mv(error));
                });
              });
  return finished.addBranch()
      .exclusiveJoin(kj::mv(progress))
      .attach(kj::defer([state] { state->cancel.store(true); }))
      .then([](Answer<Done>&& answer) { answer.Take(); });
}

}  // namespace asbuilt::api
