// `asbuilt lines ARCHIVE --scan ID | --mesh FILE | --model FILE.step [-o lines.json] [--json]`:
// the lines where the planes of `asbuilt planes` meet (seed 001 §4.3.1), clipped to where both
// planes are supported (algorithms/registration/plane_lines.hpp); the document holds the planes
// too, so a line's plane_a and plane_b are indices into it.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <utility>

#include "algorithms/registration/plane_lines.hpp"
#include "algorithms/registration/registration_json.hpp"
#include "engine/formats/output_file.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/plane_source.hpp"

namespace asbuilt::cli {
namespace {

struct LinesCliOptions {
  PlaneSourceOptions source;
  PlaneLineOptions lines;
  std::string output;
  bool json = false;
};

double Length(const PlaneLine& l) {
  return std::sqrt((l.end[0] - l.start[0]) * (l.end[0] - l.start[0]) +
                   (l.end[1] - l.start[1]) * (l.end[1] - l.start[1]) +
                   (l.end[2] - l.start[2]) * (l.end[2] - l.start[2]));
}

void PrintLines(const FoundPlanes& found, const PlaneLines& lines) {
  std::printf(
      "%zu lines of %zu planes (%llu pairs at the angle, %llu without common support, "
      "%llu too short)\n",
      lines.lines.size(), found.planes.planes.size(), static_cast<unsigned long long>(lines.pairs),
      static_cast<unsigned long long>(lines.unsupported),
      static_cast<unsigned long long>(lines.short_dropped));
  std::printf("%5s %7s %7s %9s %8s %30s %30s\n", "index", "plane_a", "plane_b", "length m", "angle",
              "start", "end");
  for (std::size_t i = 0; i < lines.lines.size(); ++i) {
    const PlaneLine& l = lines.lines[i];
    std::printf("%5zu %7u %7u %9.3f %8.2f %9.3f %9.3f %9.3f  %9.3f %9.3f %9.3f\n", i, l.plane_a,
                l.plane_b, Length(l), l.angle_degrees, l.start[0], l.start[1], l.start[2], l.end[0],
                l.end[1], l.end[2]);
  }
}

Status RunLines(const LinesCliOptions& o, const CommonOptions& common) {
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<OutputFile> out, OpenDocumentOutput(o.output));
  ASBUILT_ASSIGN_OR_RETURN(const FoundPlanes found, FindPlanesOf(o.source, common));
  ASBUILT_ASSIGN_OR_RETURN(const PlaneLines lines,
                           FindPlaneLines(found.planes.planes, found.planes.supports, o.lines));
  nlohmann::json document = PlanesDocument(found);
  document["line_parameters"] = {{"min_angle_degrees", o.lines.min_angle_degrees},
                                 {"support_distance", o.lines.support_distance},
                                 {"min_length", o.lines.min_length}};
  document["lines"] = LinesJson(lines.lines);
  document["stats"]["line_pairs"] = lines.pairs;
  document["stats"]["lines_unsupported"] = lines.unsupported;
  document["stats"]["lines_short"] = lines.short_dropped;
  return EmitDocument(document, std::move(out), o.output, o.json, common,
                      [&] { PrintLines(found, lines); });
}

}  // namespace

void AddLinesCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<LinesCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "lines",
      "Lines where the planes of a scan, mesh file or STEP model meet, clipped to where both "
      "planes are supported (seed 001 4.3.1)",
      [options, &invocation]() -> Status { return RunLines(*options, invocation.common); });
  AddPlaneSourceOptions(*command, options->source);
  command->add_option("--min-angle", options->lines.min_angle_degrees,
                      "Degrees the planes' normals differ by at least (20)");
  command->add_option("--support-distance", options->lines.support_distance,
                      "Metres from the line a plane's support counts (0.25)");
  command->add_option("--min-length", options->lines.min_length,
                      "Metres: shorter supported segments are dropped (0)");
  command->add_option("-o,--output", options->output, "lines.json, or - for stdout");
  command->add_flag("--json", options->json, "Print the planes and lines as JSON");
}

}  // namespace asbuilt::cli
