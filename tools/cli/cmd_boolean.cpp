// `asbuilt boolean S.off|S.step --subtract G.off... --add G.off... [--layers DIR|FILES...]
// -o H.step|.off|.stl|.obj|.ply [--kernel epick|epeck] [--chordal M] [--json]`: seed 001 §4.8's
// update of a solid model by closed regions G_i* (algorithms/update/solid_boolean.hpp) — the
// removed regions subtracted, then the added ones joined, each region's volume removed or added
// printed — and §5.2's layered model (algorithms/update/layered_update.hpp): every layer cut by the
// same regions, its volumes checked to add up to H's within 1e-6 relative. H written as a mesh or
// as STEP (the B-rep built on H's mesh, model/solids/mesh_brep.hpp; one named solid per layer).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>

#include "algorithms/update/layered_update.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_output.hpp"
#include "algorithms/update/solid_boolean.hpp"
#include "tools/cli/commands.hpp"

namespace asbuilt::cli {
namespace {

namespace fs = std::filesystem;

struct BooleanOptions {
  std::string model, output, kernel = "epeck";
  std::vector<std::string> subtract, add, layers;
  double chordal = 1e-3;
  bool json = false;
};

// A mesh file (or STEP, tessellated) that must hold a solid: the reader's dropped triangles are
// an error here, since the Boolean needs every face the file has.
Result<TriangleMesh> ReadInput(const std::string& path, double chordal) {
  ASBUILT_ASSIGN_OR_RETURN(SolidMesh input, ReadSolidMesh(path, chordal));
  if (input.degenerate_dropped > 0)
    return Status::BadInput(path + ": " + std::to_string(input.degenerate_dropped) +
                            " triangles repeat a vertex (degenerate triangles)");
  return std::move(input.mesh);
}

nlohmann::json RegionsJson(const std::vector<RegionChange>& regions) {
  nlohmann::json list = nlohmann::json::array();
  for (const RegionChange& r : regions)
    list.push_back({{"name", r.name},
                    {"side", std::string(RegionSideName(r.side))},
                    {"volume", r.volume},
                    {"region_volume", r.region_volume},
                    {"triangles", r.triangles}});
  return list;
}

Status RunBoolean(const BooleanOptions& o, const CommonOptions& common) {
  if (o.subtract.empty() && o.add.empty())
    return Status::InvalidArgument("boolean: give regions with --subtract and/or --add");
  SolidUpdateOptions options;
  options.kernel = o.kernel == "epeck" ? BooleanKernel::kEpeck : BooleanKernel::kEpick;
  std::vector<UpdateRegion> regions;
  for (const auto& [files, side] :
       {std::pair{&o.subtract, RegionSide::kRemoved}, std::pair{&o.add, RegionSide::kAdded}})
    for (const std::string& path : *files) {
      ASBUILT_ASSIGN_OR_RETURN(TriangleMesh mesh, ReadInput(path, o.chordal));
      regions.push_back(UpdateRegion{std::move(mesh), side, path});
    }
  ASBUILT_ASSIGN_OR_RETURN(const TriangleMesh model, ReadInput(o.model, o.chordal));
  Result<SolidUpdate> h = UpdateSolid(model, regions, options);
  if (!h.ok()) return Status(h.status().code(), o.model + ": " + h.status().message());
  nlohmann::json document = {{"model", o.model},
                             {"output", o.output},
                             {"kernel", o.kernel},
                             {"volume_before", h.value().volume_before},
                             {"volume_after", h.value().volume_after},
                             {"triangles", h.value().mesh.triangles.size()},
                             {"regions", RegionsJson(h.value().regions)}};
  std::vector<std::pair<std::string, const TriangleMesh*>> parts;
  std::optional<LayeredUpdate> layered;
  if (o.layers.empty()) {
    parts.emplace_back(fs::path(o.output).stem().string(), &h.value().mesh);
  } else {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::string> paths, LayerFiles(o.layers));
    std::vector<Layer> layers;
    for (const std::string& path : paths) {
      ASBUILT_ASSIGN_OR_RETURN(TriangleMesh mesh, ReadInput(path, o.chordal));
      layers.push_back(Layer{std::move(mesh), fs::path(path).stem().string()});
    }
    ASBUILT_ASSIGN_OR_RETURN(layered, UpdateLayers(layers, regions, options));
    const double sum = layered->volume_after, whole = h.value().volume_after;
    document["layers"] = nlohmann::json::array();
    for (std::size_t k = 0; k < layers.size(); ++k) {
      const SolidUpdate& layer = layered->layers[k];
      document["layers"].push_back({{"name", layers[k].name},
                                    {"volume_before", layer.volume_before},
                                    {"volume_after", layer.volume_after}});
      parts.emplace_back(layers[k].name, &layer.mesh);
    }
    document["layers_volume_after"] = sum;
    ASBUILT_RETURN_IF_ERROR(CheckLayersMakeUp(*layered, whole).WithContext(o.model));
  }
  ASBUILT_ASSIGN_OR_RETURN(
      const SolidPartsWritten written,
      WriteSolidParts(parts, o.output, !o.layers.empty(), "updated solid written by asbuilt boolean"));
  document["files"] = written.files;
  if (!written.step_faces.empty()) document["step_faces"] = written.step_faces;
  if (o.json) {
    std::printf("%s\n", document.dump(1).c_str());
    return Status::Ok();
  }
  if (common.quiet) return Status::Ok();
  for (const RegionChange& r : h.value().regions)
    std::printf("%s: %s %.9g m3 (region %.9g m3, %llu triangles)\n", r.name.c_str(),
                std::string(RegionSideName(r.side)).c_str(), r.volume, r.region_volume,
                static_cast<unsigned long long>(r.triangles));
  std::printf("%s: volume %.9g -> %.9g m3, %zu triangles -> %s\n", o.model.c_str(),
              h.value().volume_before, h.value().volume_after, h.value().mesh.triangles.size(),
              o.output.c_str());
  if (layered)
    for (std::size_t k = 0; k < layered->layers.size(); ++k)
      std::printf("  %s: %.9g -> %.9g m3\n", parts[k].first.c_str(),
                  layered->layers[k].volume_before, layered->layers[k].volume_after);
  return Status::Ok();
}

}  // namespace

void AddBooleanCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<BooleanOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "boolean",
      "A solid model updated by closed regions (seed 001 4.8): H = S - G* for --subtract, "
      "S + G* for --add (CGAL corefinement), the volume removed/added per region; --layers cuts "
      "a layered model layer by layer (5.2)",
      [options, &invocation]() -> Status { return RunBoolean(*options, invocation.common); });
  command->add_option("S", options->model, "The model: .off .obj .ply .stl .step")->required();
  command->add_option("--subtract", options->subtract, "Regions of material removed (G* files)");
  command->add_option("--add", options->add, "Regions of material added (G* files)");
  command->add_option("--layers", options->layers,
                      "The model's layers: files, or a folder of them (name order)");
  command->add_option("-o,--output", options->output, "H.step | .off .stl .obj .ply")->required();
  command
      ->add_option("--kernel", options->kernel,
                   "Corefinement kernel: exact constructions (epeck, default) or points rounded "
                   "as made (epick)")
      ->check(CLI::IsMember({"epick", "epeck"}));
  command->add_option("--chordal", options->chordal, "STEP tessellation tolerance, metres");
  command->add_flag("--json", options->json, "Print the result as JSON");
}

}  // namespace asbuilt::cli
