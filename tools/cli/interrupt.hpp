// SIGINT as a cancel flag for the commands that run jobs: while an InterruptFlag lives, SIGINT
// raises its flag instead of killing the process, so the job stops taking work, commits what it
// finished and returns kCancelled (exit 130; a rerun resumes or starts over, as the job says).
// With `also_terminate`, SIGTERM too (the ranks of an MPI job: mpirun forwards SIGINT and SIGTERM
// as SIGTERM).
// Owns: the SIGINT (and SIGTERM) handler, installed and restored.
// Thread-safety: one object at a time, on the main thread; the flag may be read from any thread.
#pragma once

#include <atomic>
#include <csignal>

namespace asbuilt::cli {

class InterruptFlag {
 public:
  explicit InterruptFlag(bool also_terminate = false);
  ~InterruptFlag();
  InterruptFlag(const InterruptFlag&) = delete;
  InterruptFlag& operator=(const InterruptFlag&) = delete;

  const std::atomic<bool>* flag() const;

 private:
  bool also_terminate_;
  struct sigaction previous_ {
  }, previous_term_{};
};

}  // namespace asbuilt::cli
