// FirstError: the first failure of work that runs on several threads (a TBB pipeline's stages,
// a parallel_for), kept to be returned when the work ends; later failures are dropped, because
// they are usually consequences of the first.
//
// Owns: one Status and a flag that stages poll to stop early.
// Thread-safety: every member may be called from any thread. failed() is a relaxed atomic load,
// cheap enough to poll per item.
#pragma once

#include <atomic>
#include <mutex>

#include "storage/status.hpp"

namespace asbuilt {

class FirstError {
 public:
  // Keeps `status` when it is the first failure; an ok Status is ignored.
  void Set(Status status);
  bool failed() const { return failed_.load(std::memory_order_relaxed); }
  // The first failure, or Ok. REQUIRES: the work that may Set() has ended.
  Status status() const;

 private:
  std::atomic<bool> failed_{false};
  mutable std::mutex mutex_;
  Status first_;
};

// Whether `cancel` (the SIGINT flag a job is given, or nullptr for none) has been raised: the one
// cancel check of every loop and pipeline stage.
inline bool CancelRequested(const std::atomic<bool>* cancel) {
  return cancel != nullptr && cancel->load(std::memory_order_relaxed);
}

}  // namespace asbuilt
