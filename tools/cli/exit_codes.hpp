// Process exit codes of the asbuilt CLI, and how a Status maps onto them.
//
// 0 ok · 1 usage error · 2 bad input · 3 store error · 4 internal error (documented in
// `asbuilt --help` and README.md). Thread-safety: pure functions.
#pragma once

#include "storage/status.hpp"

namespace asbuilt::cli {

enum ExitCode : int {
  kExitOk = 0,
  kExitUsage = 1,
  kExitBadInput = 2,
  kExitStore = 3,
  kExitInternal = 4,
  kExitInterrupted = 130,  // SIGINT: finished work committed, rerun resumes
};

int ExitCodeFor(const Status& status);

inline constexpr const char* kExitCodeHelp =
    "Exit codes: 0 ok, 1 usage error, 2 bad input, 3 store error, 4 internal error, "
    "130 interrupted (finished work is committed; rerun to resume).";

}  // namespace asbuilt::cli
