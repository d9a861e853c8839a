// `asbuilt mesh ARCHIVE`: the grid mesh of each scan lattice (seed 000 §4.2) into layer 'mesh'.
#include <CLI/CLI.hpp>

#include "tools/cli/commands.hpp"
#include "tools/cli/visitor_command.hpp"

namespace asbuilt::cli {
namespace {

struct MeshCliOptions {
  std::string archive, scan;
  double max_incidence = 85, max_edge_factor = 20;
  bool keep_flagged = false;
};

}  // namespace

void AddMeshCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<MeshCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "mesh",
      "Grid mesh of the scan lattice into layer 'mesh' (triangles across depth breaks left out); "
      "resumes",
      [options, &invocation]() -> Status {
        return RunVisitorCommand(invocation.common, options->archive, options->scan, "mesh",
                                 {{"max_incidence", std::to_string(options->max_incidence)},
                                  {"max_edge_factor", std::to_string(options->max_edge_factor)},
                                  {"keep_flagged", options->keep_flagged ? "1" : "0"}});
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name (default: every scan)");
  command
      ->add_option("--max-incidence", options->max_incidence,
                   "Leave out triangles seen more obliquely than this (degrees between the "
                   "triangle's normal and the ray)")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 90.0));
  command
      ->add_option("--max-edge-factor", options->max_edge_factor,
                   "Leave out triangles with an edge longer than F times the cell spacing at the "
                   "nearest vertex's range")
      ->capture_default_str()
      ->check(CLI::Range(1.0, 1000.0));
  command->add_flag("--keep-flagged", options->keep_flagged,
                    "Keep triangles with outlier or mixed-pixel vertices");
}

}  // namespace asbuilt::cli
