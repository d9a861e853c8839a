#include "tools/cli/command.hpp"

#include <CLI/CLI.hpp>

namespace asbuilt::cli {

CLI::App* AddCommand(CLI::App& app, Invocation& invocation, const char* name, const char* summary,
                     std::function<Status()> action) {
  CLI::App* command = app.add_subcommand(name, summary);
  AddCommonOptions(*command, invocation.common);
  command->parse_complete_callback(
      [&invocation, action = std::move(action)] { invocation.run = action; });
  return command;
}

}  // namespace asbuilt::cli
