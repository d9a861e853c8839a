// WorkerPool: the threads the query server runs its calls' blocking work on (LMDB reads,
// decoding, rendering), so its event loop stays free to serve every connection.
//
// Owns: a fixed set of threads and a FIFO of tasks. A task runs on one thread from start to end,
// which is what a ReadSnapshot needs (it is used and closed by the thread that opened it).
// Tasks beyond the threads wait in the queue; Stop() lets running tasks finish, drops the queued
// ones (each is told through its `dropped` flag) and joins the threads.
// Thread-safety: Submit() from any thread; Stop() once, from the owner.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace asbuilt::api {

class WorkerPool {
 public:
  // A task; `dropped` is true when the pool stops before the task could start (it must then only
  // release what it holds).
  using Task = std::function<void(bool dropped)>;

  explicit WorkerPool(std::size_t threads);
  ~WorkerPool();  // Stop()
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  void Submit(Task task);
  void Stop();

  std::size_t threads() const { return threads_.size(); }
  std::size_t queued() const;

 private:
  void Work();

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Task> queue_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace asbuilt::api
