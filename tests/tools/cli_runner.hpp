// Running the `asbuilt` CLI built with these tests (ASBUILT_CLI) as a child process, as a user
// would. Thread-safety: as tests/support/run_command.hpp.
#pragma once

#include <string>
#include <vector>

#include "tests/support/run_command.hpp"

namespace asbuilt::testing {

// `asbuilt args...`: exit code, standard output and standard error.
CommandResult Cli(std::vector<std::string> args);

}  // namespace asbuilt::testing
