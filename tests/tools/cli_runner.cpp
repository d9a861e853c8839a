#include "tests/tools/cli_runner.hpp"

namespace asbuilt::testing {

CommandResult Cli(std::vector<std::string> args) {
  args.insert(args.begin(), ASBUILT_CLI);
  return RunCommand(args);
}

}  // namespace asbuilt::testing
