// `asbuilt planes ARCHIVE --scan ID | --mesh FILE | --model FILE.step [--p-t DEG --o-t DEG --n-r N
// --k-t K] [-o planes.json] [--json]`: the planes of seed 001 §4.3.1 (Gauss-map clustering after
// Chen & Chen; a model's planar faces), numbered as the lines and match files refer to them.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <utility>

#include "engine/formats/output_file.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/plane_source.hpp"

namespace asbuilt::cli {
namespace {

struct PlanesCliOptions {
  PlaneSourceOptions source;
  std::string output;
  bool json = false;
};

void PrintPlanes(const FoundPlanes& found) {
  const GaussMapPlanes& p = found.planes;
  std::printf(
      "%zu planes from %llu points (%llu under k_T, %llu clusters, %llu merged, %llu "
      "discarded under N_r with %llu points) in %.2f s\n",
      p.planes.size(), static_cast<unsigned long long>(p.points),
      static_cast<unsigned long long>(p.below_k_t), static_cast<unsigned long long>(p.clusters),
      static_cast<unsigned long long>(p.merged),
      static_cast<unsigned long long>(p.discarded_clusters),
      static_cast<unsigned long long>(p.discarded_points), found.seconds);
  std::printf("%5s %28s %10s %10s %9s %6s\n", "index", "normal", "offset", "points", "rms mm",
              "k_p");
  for (std::size_t i = 0; i < p.planes.size(); ++i) {
    const SupportedPlane& s = p.planes[i];
    std::printf("%5zu %9.5f %9.5f %9.5f %10.4f %10llu %9.2f %6.3f\n", i, s.normal[0], s.normal[1],
                s.normal[2], s.offset, static_cast<unsigned long long>(s.points), s.rms * 1000,
                s.mean_confidence);
  }
}

Status RunPlanes(const PlanesCliOptions& o, const CommonOptions& common) {
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<OutputFile> out, OpenDocumentOutput(o.output));
  ASBUILT_ASSIGN_OR_RETURN(const FoundPlanes found, FindPlanesOf(o.source, common));
  const nlohmann::json document = PlanesDocument(found);
  return EmitDocument(document, std::move(out), o.output, o.json, common,
                      [&] { PrintPlanes(found); });
}

}  // namespace

void AddPlanesCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<PlanesCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "planes",
      "Planes by Gauss-map clustering (seed 001 4.3.1) of a scan (needs 'asbuilt normals'), a "
      "mesh file, or a STEP model's planar faces",
      [options, &invocation]() -> Status { return RunPlanes(*options, invocation.common); });
  AddPlaneSourceOptions(*command, options->source);
  command->add_option("-o,--output", options->output, "planes.json, or - for stdout");
  command->add_flag("--json", options->json, "Print the planes as JSON");
}

}  // namespace asbuilt::cli
