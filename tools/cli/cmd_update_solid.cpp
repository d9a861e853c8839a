// `asbuilt update-solid ARCHIVE --model S.step|S.off --scan ID... [--seed-pixel U,V | --box
// U0,V0,U1,V1 | --threshold K] [--method contour|threshold] [--bbox ... | --rect ...] [--layers
// DIR|FILES] -o H.step|.off|.stl|.obj|.ply [--report FILE] [--json]`: seed 001's whole update of
// a solid model by the scans' meshes (algorithms/update/solid_update_run.hpp): K written as each
// scan's `distance` layer, the regions segmented and written as its `regions` layer, each closed
// into G*, made a solid, and applied to the model by a Boolean (H = S − G* / S ∪ G*), a layered
// model cut layer by layer. Each stage is also a command of its own (`distance`, `segment`,
// `close`, `mesh-to-solid`, `boolean`).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "algorithms/update/mesh_output.hpp"
#include "algorithms/update/solid_update_run.hpp"
#include "engine/run/archive_lock.hpp"
#include "engine/run/progress.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"
#include "tools/cli/interrupt.hpp"
#include "tools/cli/segment_options.hpp"

namespace asbuilt::cli {
namespace {

namespace fs = std::filesystem;

struct UpdateSolidCliOptions {
  std::string archive, model, output, report, kernel = "epeck", regions_out;
  std::vector<std::string> scans, layers;
  SegmentOptions segment;
  CloseParams close;
  std::optional<double> remesh;
  double chordal = 1e-3, overlap = 0.5;
  bool skip_failed = false, allow_empty = false, json = false;
};

nlohmann::json RegionJson(const RegionOutcome& r) {
  nlohmann::json j = {{"id", r.patch.id},
                      {"side", std::string(RegionSideName(r.patch.side))},
                      {"vertices", r.patch.vertices},
                      {"area_m2", r.patch.area},
                      {"mean_k", r.patch.mean_k},
                      {"peak_k", r.patch.peak_k}};
  if (!r.error.empty()) {
    j["error"] = r.error;
    return j;
  }
  j["closed"] = {
      {"criterion", r.closing.criterion},     {"offset", r.closing.offset},
      {"triangles", r.closing.triangles},     {"volume_m3", r.closing.volume},
      {"gaps_filled", r.closing.gaps_filled}, {"border_centroid", r.closing.plane_point}};
  if (r.closing.criterion == 3)
    j["closed"]["extrusion"] = {{"direction", r.closing.extrusion_direction},
                                {"tilt_deg", r.closing.extrusion_tilt_deg},
                                {"tries", r.closing.extrusion_tries},
                                {"triangles_peeled", r.closing.triangles_peeled},
                                {"longest_m", r.closing.cover_distance},
                                {"shortest_m", r.closing.extrusion_min_length}};
  if (!r.closing.plane_error.empty()) j["closed"]["plane_error"] = r.closing.plane_error;
  j["solid_faces"] = r.solid_faces;
  j["volume_changed_m3"] = r.change.volume;
  return j;
}

nlohmann::json Report(const UpdateSolidCliOptions& o, const SolidUpdateOutcome& out,
                      const SolidPartsWritten& written) {
  nlohmann::json stages = nlohmann::json::array(), regions = nlohmann::json::array();
  double total = 0;
  for (const StageTime& s : out.stages) {
    stages.push_back({{"stage", s.stage}, {"seconds", s.seconds}, {"cpu_seconds", s.cpu_seconds}});
    total += s.seconds;
  }
  for (const RegionOutcome& r : out.regions)
    regions.push_back(RegionJson(r));
  nlohmann::json j = {
      {"archive", o.archive},
      {"model", o.model},
      {"scans", o.scans},
      {"sector", {{"vertices", out.sector_vertices}, {"triangles", out.sector_triangles}}},
      {"dropped_components", out.dropped_components},
      {"overlapping_vertices", out.overlapping_vertices},
      {"stages", stages},
      {"seconds", total},
      {"regions", regions},
      {"volume_before", out.h.volume_before},
      {"volume_after", out.h.volume_after},
      {"triangles", out.h.mesh.triangles.size()},
      {"files", written.files}};
  if (out.layered) {
    j["layers"] = nlohmann::json::array();
    for (std::size_t k = 0; k < out.layered->layers.size(); ++k)
      j["layers"].push_back({{"name", out.layer_names[k]},
                             {"volume_before", out.layered->layers[k].volume_before},
                             {"volume_after", out.layered->layers[k].volume_after}});
  }
  return j;
}

void PrintReport(const SolidUpdateOutcome& out, const std::string& output) {
  std::printf("sector: %llu vertices, %llu triangles\n",
              static_cast<unsigned long long>(out.sector_vertices),
              static_cast<unsigned long long>(out.sector_triangles));
  if (out.dropped_components > 0 || out.overlapping_vertices > 0)
    std::printf(
        "segmentation: %llu components under --min-vertices left out, %llu vertices in "
        "two regions given to the first\n",
        static_cast<unsigned long long>(out.dropped_components),
        static_cast<unsigned long long>(out.overlapping_vertices));
  for (const StageTime& s : out.stages)
    std::printf("  %-28s %8.2f s (CPU %.2f s)\n", s.stage.c_str(), s.seconds, s.cpu_seconds);
  for (const RegionOutcome& r : out.regions) {
    std::printf("region %u (%s): %llu vertices, %.4f m², mean K %.1f mm, peak K %.1f mm",
                r.patch.id, std::string(RegionSideName(r.patch.side)).c_str(),
                static_cast<unsigned long long>(r.patch.vertices), r.patch.area,
                r.patch.mean_k * 1e3, r.patch.peak_k * 1e3);
    if (!r.error.empty())
      std::printf(": left out (%s)\n", r.error.c_str());
    else
      std::printf(", criterion %d, %s %.6f m³\n", r.closing.criterion,
                  r.patch.side == RegionSide::kRemoved ? "removed" : "added", r.change.volume);
  }
  std::printf("model: %.6f -> %.6f m³, %zu triangles -> %s\n", out.h.volume_before,
              out.h.volume_after, out.h.mesh.triangles.size(), output.c_str());
}

Status WriteClosedRegions(const std::string& dir, const SolidUpdateOutcome& out) {
  std::error_code error;
  fs::create_directories(dir, error);
  if (error) return Status::IoError(dir + ": " + error.message());
  std::size_t next = 0;
  for (const RegionOutcome& r : out.regions) {
    if (!r.error.empty()) continue;
    const std::string path = (fs::path(dir) / ("region-" + std::to_string(r.patch.id) + ".off"));
    ASBUILT_RETURN_IF_ERROR(WriteSolidMesh(
        out.closed[next++], path,
        "G* of region " + std::to_string(r.patch.id) + " written by asbuilt update-solid", 15));
  }
  return Status::Ok();
}

Status RunUpdateSolid(const UpdateSolidCliOptions& o, const CommonOptions& common) {
  ASBUILT_ASSIGN_OR_RETURN(ArchiveLock lock, ArchiveLock::Acquire(o.archive, "update-solid"));
  ASBUILT_RETURN_IF_ERROR(RequireMergedArchive(o.archive, "update-solid"));
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(o.archive, {}));
  ASBUILT_ASSIGN_OR_RETURN(const auto all, ReadScans(*store));
  SolidUpdateRun run;
  for (const std::string& id : o.scans) {
    ASBUILT_ASSIGN_OR_RETURN(run.scans.emplace_back(), FindScan(all, id));
  }
  run.model_path = o.model;
  run.layer_paths = o.layers;
  run.chordal = o.chordal;
  run.remesh_edge = o.remesh;
  ASBUILT_ASSIGN_OR_RETURN(run.sector, SectorOptions(o.segment, run.scans[0]));
  ASBUILT_ASSIGN_OR_RETURN(run.segment, MakeSegmentRequest(o.segment, run.scans[0]));
  run.close = o.close;
  run.boolean.kernel = o.kernel == "epeck" ? BooleanKernel::kEpeck : BooleanKernel::kEpick;
  run.skip_failed_regions = o.skip_failed;
  run.allow_empty = o.allow_empty;
  run.overlap_distance = o.overlap;
  run.memory_bytes = common.memory_bytes;
  const InterruptFlag interrupt;
  run.cancel = interrupt.flag();
  std::unique_ptr<ProgressReporter> progress;
  run.on_stage = [&](std::string_view stage) {
    if (progress) progress->Finish();
    progress =
        std::make_unique<ProgressReporter>(std::string(stage), 0, "tiles", common.progress, stderr);
  };
  run.on_tiles = [&](std::uint64_t, std::uint64_t total) {
    progress->SetTotal(total);
    progress->Advance(1);
  };
  Result<SolidUpdateOutcome> outcome = RunSolidUpdate(*store, run);
  if (progress) progress->Finish();
  if (!outcome.ok()) return outcome.status();
  const SolidUpdateOutcome& out = outcome.value();

  std::vector<std::pair<std::string, const TriangleMesh*>> parts;
  if (out.layered) {
    for (std::size_t k = 0; k < out.layered->layers.size(); ++k)
      parts.emplace_back(out.layer_names[k], &out.layered->layers[k].mesh);
  } else {
    parts.emplace_back(fs::path(o.output).stem().string(), &out.h.mesh);
  }
  ASBUILT_ASSIGN_OR_RETURN(const SolidPartsWritten written,
                           WriteSolidParts(parts, o.output, out.layered.has_value(),
                                           "updated solid written by asbuilt update-solid"));
  if (!o.regions_out.empty()) ASBUILT_RETURN_IF_ERROR(WriteClosedRegions(o.regions_out, out));
  const nlohmann::json report = Report(o, out, written);
  if (!o.report.empty()) {
    std::ofstream file(o.report);
    file << report.dump(1) << "\n";
    if (!file) return Status::IoError(o.report + ": cannot write the report");
  }
  if (o.json)
    std::printf("%s\n", report.dump(1).c_str());
  else if (!common.quiet)
    PrintReport(out, o.output);
  return Status::Ok();
}

}  // namespace

void AddUpdateSolidCommand(CLI::App& app, Invocation& invocation) {
  auto o = std::make_shared<UpdateSolidCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "update-solid",
      "Update a solid model with scans' meshes (seed 001, stages 1-8): distances K, segmented "
      "regions, each closed into G*, H = S - G* / S + G*; layered models layer by layer",
      [o, &invocation]() -> Status { return RunUpdateSolid(*o, invocation.common); });
  command->add_option("archive", o->archive, "Archive directory")->required();
  command->add_option("--model", o->model, "The model S: .step .stp .off .obj .ply .stl (world)")
      ->required();
  command
      ->add_option("--scan", o->scans,
                   "Scan id or name, repeatable (registered to the model; needs 'asbuilt mesh')")
      ->required();
  command->add_option("--layers", o->layers,
                      "The model's layers (seed 001 5.2): files, or a folder of them");
  AddSegmentOptions(command, o->segment);
  command->add_option("--epsilon", o->close.epsilon,
                      "Closing: a border within this RMS of its plane takes criterion 1 (metres)");
  command->add_option("--offset", o->close.offset,
                      "Closing: the cover's distance d (metres; default 2 % of the perimeter)");
  command->add_option("--remesh", o->remesh,
                      "Re-mesh the model to this edge length before the distances (metres)");
  command
      ->add_option("--kernel", o->kernel,
                   "Corefinement kernel: epeck (default, as `boolean` and the library: exact "
                   "through all regions) or epick (rounded per region; crashed inside CGAL on "
                   "three stations' overlapping regions)")
      ->check(CLI::IsMember({"epick", "epeck"}));
  command->add_option("--chordal", o->chordal, "STEP tessellation tolerance, metres");
  command->add_option("--overlap", o->overlap,
                      "A sector with no vertex within this of the model does not overlap it");
  command->add_flag("--skip-failed-regions", o->skip_failed,
                    "Leave out (and report) regions that cannot be closed, instead of failing");
  command->add_flag("--allow-empty", o->allow_empty,
                    "Write H = S when no region is applied (otherwise that is an error)");
  command->add_option("--regions-out", o->regions_out,
                      "Write each region's G* as DIR/region-N.off");
  command->add_option("-o,--output", o->output, "H: .step .stp .off .obj .ply .stl")->required();
  command->add_option("--report", o->report, "Write the report as JSON to FILE");
  command->add_flag("--json", o->json, "Print the report as JSON");
}

}  // namespace asbuilt::cli
