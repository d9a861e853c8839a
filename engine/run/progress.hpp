// ProgressReporter: what long work shows the person waiting for it.
//
// Owns: the terminal progress bar (done/total, rate, ETA) and the machine-readable JSON-lines
// form (one line per second). `auto` draws the bar only when the output is a terminal, so piped
// runs stay quiet unless `--progress bar|json` asks.
// Thread-safety: Advance() may be called from any number of threads at once; printing is
// serialised internally. Finish() is called once, by the owner, after all Advance() calls.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <mutex>
#include <string>
#include <string_view>

#include "storage/status.hpp"

namespace asbuilt {

enum class ProgressMode { kAuto, kBar, kJson, kNone };

// "auto" | "bar" | "json" | "none"; anything else is kInvalidArgument.
Result<ProgressMode> ParseProgressMode(std::string_view text);

class ProgressReporter {
 public:
  // `total` units (0 = unknown: no percentage or ETA), named `unit` ("tiles", "points").
  // `rate_unit` names the second counter whose rate is shown ("points"); empty = rate of `unit`.
  // `out` must outlive the reporter. `min_interval` is the shortest time between two updates.
  ProgressReporter(std::string task, std::uint64_t total, std::string unit, ProgressMode mode,
                   std::FILE* out = stderr, std::string rate_unit = "",
                   std::chrono::milliseconds min_interval = std::chrono::milliseconds(0));
  ~ProgressReporter();
  ProgressReporter(const ProgressReporter&) = delete;
  ProgressReporter& operator=(const ProgressReporter&) = delete;

  void Advance(std::uint64_t units, std::uint64_t rate_items = 0);
  void SetTotal(std::uint64_t total) { total_.store(total, std::memory_order_relaxed); }
  // Prints the final state (bar: with a newline; json: a line with "done": true).
  void Finish();

  bool enabled() const { return mode_ != ProgressMode::kNone; }
  std::uint64_t done() const { return done_.load(std::memory_order_relaxed); }
  std::uint64_t total() const { return total_.load(std::memory_order_relaxed); }
  std::uint64_t rate_items() const { return items_.load(std::memory_order_relaxed); }

 private:
  void Print(bool final_line);

  std::string task_, unit_, rate_unit_;
  ProgressMode mode_;
  std::FILE* out_;
  std::chrono::milliseconds min_interval_;
  std::chrono::steady_clock::time_point start_;
  std::atomic<std::uint64_t> total_, done_{0}, items_{0};
  std::atomic<std::int64_t> last_print_ns_{0};
  std::mutex print_mutex_;
  bool finished_ = false;
};

}  // namespace asbuilt
