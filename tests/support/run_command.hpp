// Runs a program as a child process and captures what it prints, for tests that exercise the
// CLI as a user would. Thread-safety: reentrant.
#pragma once

#include <string>
#include <vector>

namespace asbuilt::testing {

struct CommandResult {
  int exit_code = -1;    // the exit status, or 128 + signal when killed
  std::string out, err;  // standard output and standard error
};

// Runs `argv[0]` (a path) with `argv`; `input` is written to its standard input.
CommandResult RunCommand(const std::vector<std::string>& argv, const std::string& input = "");

}  // namespace asbuilt::testing
