#include "tools/cli/common_options.hpp"

#include <CLI/CLI.hpp>
#include <thread>

#include "storage/byte_size.hpp"

namespace asbuilt::cli {

unsigned CommonOptions::EffectiveThreads() const {
  if (threads > 0) return threads;
  const unsigned cores = std::thread::hardware_concurrency();
  return cores > 0 ? cores : 1;
}

void AddCommonOptions(CLI::App& app, CommonOptions& options) {
  app.add_option("--threads", options.threads, "Worker threads (default: all cores)")
      ->check(CLI::Range(0u, 1024u))
      ->group("Common");
  app.add_option("--memory", options.memory_text, "Memory budget, e.g. 512M, 2G (default 1G)")
      ->group("Common");
  app.add_option("--progress", options.progress_text,
                 "Progress display: auto (bar on a terminal), bar, json (a line per second), none")
      ->group("Common");
  app.add_flag("--quiet,-q", options.quiet, "Print only errors and requested output")
      ->group("Common");
}

Status FinalizeCommonOptions(CommonOptions& options) {
  auto memory = ParseByteSize(options.memory_text);
  if (!memory.ok()) return memory.status().WithContext("--memory");
  if (*memory < (16ull << 20))
    return Status::InvalidArgument("--memory: budget " + options.memory_text +
                                   " is below the 16M minimum");
  options.memory_bytes = *memory;
  auto progress = ParseProgressMode(options.progress_text);
  if (!progress.ok()) return progress.status().WithContext("--progress");
  options.progress = options.quiet ? ProgressMode::kNone : *progress;
  return Status::Ok();
}

}  // namespace asbuilt::cli
