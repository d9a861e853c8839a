// asbuilt: the command-line edge of the engine. Parses arguments, runs one command, turns its
// Status into a one-line message and an exit code. Exceptions are caught here and only here.
#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "tools/cli/command.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/exit_codes.hpp"
#include "tools/cli/visitor_command.hpp"

namespace {

using asbuilt::cli::Invocation;

// The command table: every command of the CLI, in the order `--help` lists them.
using AddFunction = void (*)(CLI::App&, Invocation&);
constexpr AddFunction kCommands[] = {
    asbuilt::cli::AddIngestCommand,
    asbuilt::cli::AddMergeCommand,
    asbuilt::cli::AddInfoCommand,
    asbuilt::cli::AddVerifyCommand,
    asbuilt::cli::AddExportPointsCommand,
    asbuilt::cli::AddExportImageCommand,
    asbuilt::cli::AddAlgorithmVisitorCommands,  // smooth, normals, mesh: the visitor table
    asbuilt::cli::AddImageCommand,
    asbuilt::cli::AddViewCommand,
    asbuilt::cli::AddPickCommand,
    asbuilt::cli::AddTilesCommand,
    asbuilt::cli::AddExportMeshCommand,
    asbuilt::cli::AddFitCommand,
    asbuilt::cli::AddDetectCommand,
    asbuilt::cli::AddPlanesCommand,
    asbuilt::cli::AddLinesCommand,
    asbuilt::cli::AddDistanceCommand,
    asbuilt::cli::AddSegmentCommand,
    asbuilt::cli::AddModelCommand,
    asbuilt::cli::AddPoseCommand,
    asbuilt::cli::AddRegisterCommand,
    asbuilt::cli::AddExportModelCommand,
    asbuilt::cli::AddCheckSolidCommand,
    asbuilt::cli::AddMeshToSolidCommand,
    asbuilt::cli::AddRemeshCommand,
    asbuilt::cli::AddCloseCommand,
    asbuilt::cli::AddBooleanCommand,
    asbuilt::cli::AddUpdateSolidCommand,
    asbuilt::cli::AddSimulateCommand,
    asbuilt::cli::AddServeCommand,
    asbuilt::cli::AddStudioCommand,
    asbuilt::cli::AddQueryCommand,
    asbuilt::cli::AddBenchCommand,
};

bool IsKnownCommand(const CLI::App& app, const std::string& name) {
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (sub->get_name() == name) return true;
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace asbuilt::cli;
  // Past a file size limit, writes must fail with EFBIG (reported as a store error) instead of
  // the default SIGXFSZ killing the process mid-commit.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{
      "asbuilt: out-of-core data engine with a tile database for terrestrial laser scans.\n"
      "Run 'asbuilt <command> --help' for a command's options.",
      "asbuilt"};
  app.set_version_flag("--version", std::string("asbuilt ") + ASBUILT_VERSION);
  app.require_subcommand(1);
  app.footer(kExitCodeHelp);

  Invocation invocation;
  invocation.arguments.assign(argv + 1, argv + argc);
  for (AddFunction add : kCommands)
    add(app, invocation);

  if (argc >= 2 && argv[1][0] != '-' && !IsKnownCommand(app, argv[1])) {
    std::fprintf(stderr, "asbuilt: unknown command '%s' (run 'asbuilt --help' for the list)\n",
                 argv[1]);
    return kExitUsage;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::string hint = "asbuilt";
    if (argc >= 2 && IsKnownCommand(app, argv[1])) hint += std::string(" ") + argv[1];
    std::fprintf(stderr, "asbuilt: %s (run '%s --help')\n", e.what(), hint.c_str());
    return kExitUsage;
  }

  try {
    if (auto status = FinalizeCommonOptions(invocation.common); !status.ok()) {
      std::fprintf(stderr, "asbuilt: %s\n", status.message().c_str());
      return kExitUsage;
    }
    const asbuilt::Status status =
        invocation.run ? invocation.run() : asbuilt::Status::Internal("no command ran");
    if (!status.ok()) {
      std::fprintf(stderr, "asbuilt: %s\n", status.ToString().c_str());
      return ExitCodeFor(status);
    }
    return invocation.exit_code.value_or(kExitOk);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "asbuilt: internal error: %s\n", e.what());
    return kExitInternal;
  }
}
