// SIGINT as a cancel flag for the commands that run jobs: while an InterruptFlag lives, SIGINT
// raises its flag instead of killing the process, so the job stops taking work, commits what it
// finished and returns kCancelled (exit 130; a rerun resumes or starts over, as the job says).
// Owns: the SIGINT handler, installed and restored.
// Thread-safety: one object at a time, on the main thread; the flag may be read from any thread.
#pragma once

#include <atomic>
#include <csignal>

namespace asbuilt::cli {

class InterruptFlag {
 public:
  InterruptFlag();
  ~InterruptFlag();
  InterruptFlag(const InterruptFlag&) = delete;
  InterruptFlag& operator=(const InterruptFlag&) = delete;

  const std::atomic<bool>* flag() const;

 private:
  struct sigaction previous_ {};
};

}  // namespace asbuilt::cli
