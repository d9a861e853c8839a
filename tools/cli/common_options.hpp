// Options every asbuilt command takes: --threads, --memory, --progress, --quiet.
//
// Owns: their declaration on a CLI11 app and their validation into CommonOptions.
// Thread-safety: used on the main thread while parsing only.
#pragma once

#include <cstdint>
#include <string>

#include "engine/run/progress.hpp"
#include "storage/status.hpp"

namespace CLI {
class App;
}

namespace asbuilt::cli {

struct CommonOptions {
  unsigned threads = 0;                     // 0 = all cores
  std::string memory_text = "1G";           // as the user wrote it
  std::uint64_t memory_bytes = 1ull << 30;  // validated budget
  std::string progress_text = "auto";
  ProgressMode progress = ProgressMode::kAuto;
  bool quiet = false;
  bool quantum_given = false;  // set by commands that take --quantum

  unsigned EffectiveThreads() const;
};

// Adds the common options to `app` (every subcommand inherits them through fallthrough).
void AddCommonOptions(CLI::App& app, CommonOptions& options);

// Validates the texts into values; kInvalidArgument names the bad option.
Status FinalizeCommonOptions(CommonOptions& options);

}  // namespace asbuilt::cli
