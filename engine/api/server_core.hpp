// What the connections of one query server share, and what one connection tells the server.
// Internal to the server library (engine/api/server.cpp, archive_service.cpp).
//
// Owns: the server's counters (ServerStats), the job threads, and ConnectionControl —
// the per-connection call count and the way a call ends its connection after a bad message.
// Thread-safety: counters are atomic (workers read them); ConnectionControl and everything else
// is used on the event loop thread only, except JobThreads (any thread).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "engine/api/server.hpp"
#include "engine/api/worker_pool.hpp"
#include "engine/archive/archive_federation.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt::api {

struct ServerCounters {
  std::atomic<std::uint32_t> connections{0};
  std::atomic<std::uint32_t> calls_in_flight{0};
  std::atomic<std::uint64_t> buffered_bytes{0};
  std::atomic<std::uint64_t> calls_served{0};
  std::atomic<std::uint64_t> calls_failed{0};
  std::atomic<std::uint64_t> connections_refused{0};
  std::atomic<std::uint64_t> connections_aborted{0};
};

// Threads of visitor jobs and jobs (a job runs for minutes: it does not take a worker). Joined at
// stop.
class JobThreads {
 public:
  ~JobThreads() { JoinAll(); }
  // Runs `body` on a thread of its own; `body` calls `ended()` once its work is over (before it
  // hands its result to anyone), so Running() never counts a job whose caller has its answer.
  void Start(std::function<void(const std::function<void()>& ended)> body);
  void JoinAll();
  // Jobs whose thread has not finished yet.
  std::uint32_t Running();

 private:
  struct Job {
    std::thread thread;
    std::shared_ptr<std::atomic<bool>> done;
  };
  std::mutex mutex_;
  std::vector<Job> jobs_;
};

struct ServerCore {
  // The archive served: its base and the shards of an unmerged --cluster job (read-only); reads
  // of a scan go to the store holding it.
  const FederatedArchive& archive;
  TileStore& store;  // the archive's base: the feature model, and every write
  const ServerOptions& options;
  std::span<const VisitorEntry> visitors;
  std::span<const JobEntry> job_table;
  const ModelFunctions& model;
  WorkerPool& pool;
  std::string archive_name;   // the directory's last component
  std::uint64_t call_memory;  // --memory share of one call (RenderImage, RenderView)
  ServerCounters counters;
  JobThreads jobs;
  std::atomic<bool> stopping{false};
};

// One connection's view of itself, held by its services.
class ConnectionControl {
 public:
  explicit ConnectionControl(std::uint32_t max_calls) : max_calls_(max_calls) {}

  // Counts a call in; false when the connection already has max_calls calls in progress.
  bool BeginCall() {
    if (calls_ >= max_calls_) return false;
    ++calls_;
    return true;
  }
  void EndCall() { --calls_; }
  std::uint32_t max_calls() const { return max_calls_; }

  // Ends the connection after the current turn of the event loop (a message that broke the
  // limits). Does nothing once the connection is gone.
  void Abort(const std::string& reason) {
    if (on_abort) on_abort(reason);
  }
  std::function<void(const std::string& reason)> on_abort;  // set by the connection

 private:
  std::uint32_t max_calls_;
  std::uint32_t calls_ = 0;
};

}  // namespace asbuilt::api
