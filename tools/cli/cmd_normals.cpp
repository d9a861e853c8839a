// `asbuilt normals ARCHIVE`: PCA normals and planarity confidence (seed 001 §4.3.1).
#include <CLI/CLI.hpp>

#include "tools/cli/commands.hpp"
#include "tools/cli/visitor_command.hpp"

namespace asbuilt::cli {
namespace {

struct NormalsCliOptions {
  std::string archive, scan;
  int window = 5;
};

}  // namespace

void AddNormalsCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<NormalsCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "normals",
      "Normals facing the scanner with planarity confidence into layer 'normals'; resumes",
      [options, &invocation]() -> Status {
        return RunVisitorCommand(invocation.common, options->archive, options->scan, "normals",
                                 {{"window", std::to_string(options->window)}});
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name (default: every scan)");
  command->add_option("--window", options->window, "Window of K x K grid cells (odd)")
      ->capture_default_str()
      ->check(CLI::Range(3, 65));
}

}  // namespace asbuilt::cli
