// `asbuilt smooth ARCHIVE`: the moving robust estimate (seed 000 §4.1) into layer `smoothed`.
#include <CLI/CLI.hpp>

#include "tools/cli/commands.hpp"
#include "tools/cli/visitor_command.hpp"

namespace asbuilt::cli {
namespace {

struct SmoothCliOptions {
  std::string archive, scan, estimator = "tukey";
  int window = 7;
  double sigma_spatial = 0;
};

}  // namespace

void AddSmoothCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<SmoothCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "smooth",
      "Robust smoothing of scans into layer 'smoothed' (outliers flagged); resumes when rerun",
      [options, &invocation]() -> Status {
        VisitorParameters parameters{{"estimator", options->estimator},
                                     {"window", std::to_string(options->window)}};
        char sigma[32];
        std::snprintf(sigma, sizeof sigma, "%.17g", options->sigma_spatial);
        parameters.Set("sigma_spatial", sigma);
        return RunVisitorCommand(invocation.common, options->archive, options->scan, "smooth",
                                 parameters);
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name (default: every scan)");
  command
      ->add_option("--estimator", options->estimator,
                   "tukey (bi-weight, eq. 4.2), lorentz, or ls (least squares, the MLS baseline)")
      ->capture_default_str()
      ->check(CLI::IsMember({"tukey", "lorentz", "ls"}));
  command->add_option("--window", options->window, "Window of K x K grid cells (odd)")
      ->capture_default_str()
      ->check(CLI::Range(3, 65));
  command
      ->add_option("--sigma-spatial", options->sigma_spatial,
                   "Width S of the Gaussian spatial weight in metres (0: the window's footprint)")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 1000.0));
}

}  // namespace asbuilt::cli
