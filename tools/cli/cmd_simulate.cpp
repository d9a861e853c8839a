// `asbuilt simulate --scene NAME|scene.json --stations N|stations.json [--grid COLSxROWS]
//  [--layout area|around|survey] -o OUT.ptx|- [--truth TRUTH.json] [--labels FILE] [--seed S]
//  [--model-out M.off]
//  [--layers-out DIR]`: synthetic terrestrial laser scans of a scene as PTX, with the ground truth
// (objects, damage regions, stations, per-cell labels) and the scene's undamaged solid model.
#include <oneapi/tbb/task_arena.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "engine/formats/mesh_file_writer.hpp"
#include "engine/formats/output_file.hpp"
#include "engine/run/progress.hpp"
#include "tools/cli/commands.hpp"
#include "tools/simulator/builtin_scenes.hpp"
#include "tools/simulator/scene_json.hpp"
#include "tools/simulator/scene_mesh.hpp"
#include "tools/simulator/simulator.hpp"
#include "tools/simulator/survey_layout.hpp"

namespace asbuilt::cli {
namespace {

struct SimulateOptions {
  std::string scene;
  std::string stations = "1";
  std::string layout = "area";  // a count's stations: in the station area, or around the objects
  std::string grid;
  std::string output;
  std::string truth;
  std::string labels;
  std::uint64_t seed = 1;
  std::string model_out;   // the undamaged solid as one closed mesh, or the objects' surfaces
  std::string layers_out;  // a folder for its layers, layer-K.off
};

// A path to an existing file or anything ending in .json is a scene file; else a built-in name.
Result<sim::Scene> LoadScene(const std::string& argument) {
  std::error_code error;
  const bool is_file = std::filesystem::is_regular_file(argument, error);
  if (is_file || argument.ends_with(".json")) return sim::LoadSceneFile(argument);
  return sim::BuiltinScene(argument);
}

// "COLSxROWS", e.g. "1440x600".
Status ParseGrid(const std::string& text, sim::ScannerSettings& settings) {
  const auto x = text.find_first_of("xX");
  auto number = [](const std::string& digits, std::uint32_t& out) {
    if (digits.empty() || digits.size() > 10 ||
        digits.find_first_not_of("0123456789") != std::string::npos)
      return false;
    const unsigned long long value = std::stoull(digits);
    if (value < 1 || value > 0xFFFFFFFFull) return false;
    out = static_cast<std::uint32_t>(value);
    return true;
  };
  std::uint32_t columns = 0, rows = 0;
  if (x == std::string::npos || !number(text.substr(0, x), columns) ||
      !number(text.substr(x + 1), rows))
    return Status::InvalidArgument("--grid: '" + text +
                                   "' is not COLSxROWS with positive integers (e.g. 1440x600)");
  settings.columns = columns;
  settings.rows = rows;
  if (Status status = settings.Validate(); !status.ok())
    return Status::InvalidArgument("--grid: " + status.message());
  return Status::Ok();
}

// --layout survey adds its targets to `scene`.
Result<std::vector<sim::Station>> LoadStations(const SimulateOptions& options, sim::Scene& scene) {
  const std::string& argument = options.stations;
  std::vector<sim::Station> stations;
  if (!argument.empty() && argument.find_first_not_of("0123456789") == std::string::npos) {
    if (argument.size() > 6) return Status::InvalidArgument("--stations: too many stations");
    if (options.layout == "survey") {
      ASBUILT_ASSIGN_OR_RETURN(stations,
                               sim::PlanSurvey(scene, std::stoi(argument), scene.scanner));
    } else if (options.layout == "around") {
      ASBUILT_ASSIGN_OR_RETURN(stations,
                               sim::PlaceStationsAround(scene, std::stoi(argument), scene.scanner));
    } else {
      ASBUILT_ASSIGN_OR_RETURN(stations,
                               sim::PlaceStations(scene, std::stoi(argument), scene.scanner));
    }
  } else {
    ASBUILT_ASSIGN_OR_RETURN(stations, sim::LoadStationsFile(argument, scene.scanner));
  }
  if (!options.grid.empty())
    for (sim::Station& station : stations)
      ASBUILT_RETURN_IF_ERROR(ParseGrid(options.grid, station.scanner));
  return stations;
}

Status WriteMesh(const sim::ClosedMesh& mesh, const std::string& path, const char* comment) {
  ASBUILT_ASSIGN_OR_RETURN(const MeshFileFormat format, ParseMeshFileFormat(path));
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<OutputFile> out, OutputFile::Open(path));
  // 6 decimals: micrometres, exact for the models' millimetre dimensions.
  MeshFileWriter writer(*out, format, comment, 6);
  ASBUILT_RETURN_IF_ERROR(writer.Begin(mesh.vertices.size(), mesh.triangles.size()));
  for (const sim::Vec3& v : mesh.vertices)
    ASBUILT_RETURN_IF_ERROR(writer.Vertex({v.x(), v.y(), v.z()}, 0.0f));
  for (const auto& t : mesh.triangles)
    ASBUILT_RETURN_IF_ERROR(writer.Face(t[0], t[1], t[2]));
  return out->Commit();
}

Status WriteSlabMesh(const sim::SlabModel& model, std::size_t first, std::size_t end,
                     const std::string& path) {
  return WriteMesh(sim::BuildSlabMesh(model, first, end), path,
                   "undamaged solid written by asbuilt simulate");
}

// --model-out and --layers-out: the scene's undamaged solid, whole and layer by layer; a scene
// without one (the hall, the pipe rack): --model-out writes its objects' surfaces
// (scene_mesh.hpp), its design model.
Status WriteModelFiles(const SimulateOptions& options, const sim::Scene& scene) {
  if (options.model_out.empty() && options.layers_out.empty()) return Status::Ok();
  if (!scene.model && !options.layers_out.empty())
    return Status::InvalidArgument("--layers-out: scene '" + scene.name +
                                   "' has no undamaged solid model (monument-damaged has one)");
  if (!scene.model) {
    auto mesh = sim::MeshSceneSurfaces(scene);
    if (!mesh.ok()) return Status::InvalidArgument("--model-out: " + mesh.status().message());
    return WriteMesh(*mesh, options.model_out,
                     "scene surfaces (design model) written by asbuilt simulate");
  }
  const sim::SlabModel& model = *scene.model;
  if (!options.model_out.empty())
    ASBUILT_RETURN_IF_ERROR(WriteSlabMesh(model, 0, model.slabs.size(), options.model_out));
  if (options.layers_out.empty()) return Status::Ok();
  std::error_code error;
  std::filesystem::create_directories(options.layers_out, error);
  if (error)
    return Status::IoError(options.layers_out + ": cannot create the folder: " + error.message());
  std::size_t first = 0;
  for (std::size_t k = 0; k < model.layer_ends.size(); ++k) {
    const std::string path =
        (std::filesystem::path(options.layers_out) / ("layer-" + std::to_string(k + 1) + ".off"))
            .string();
    ASBUILT_RETURN_IF_ERROR(WriteSlabMesh(model, first, model.layer_ends[k], path));
    first = model.layer_ends[k];
  }
  return Status::Ok();
}

Status RunSimulate(const SimulateOptions& options, const CommonOptions& common) {
  ASBUILT_ASSIGN_OR_RETURN(sim::Scene scene, LoadScene(options.scene));
  ASBUILT_RETURN_IF_ERROR(WriteModelFiles(options, scene));
  ASBUILT_ASSIGN_OR_RETURN(std::vector<sim::Station> stations, LoadStations(options, scene));
  std::uint64_t cells = 0;
  for (const sim::Station& station : stations)
    cells += station.scanner.Cells();

  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<sim::FileSink> ptx, sim::FileSink::Open(options.output));
  std::unique_ptr<sim::FileSink> labels;
  if (!options.labels.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(labels, sim::FileSink::Open(options.labels));
  }

  ProgressReporter progress("simulate", cells, "points", common.progress, stderr, "",
                            std::chrono::milliseconds(200));
  sim::SimulationOptions simulation;
  simulation.seed = options.seed;
  simulation.on_progress = [&progress](std::uint64_t n) { progress.Advance(n, n); };
  const auto start = std::chrono::steady_clock::now();
  Result<std::vector<sim::StationStats>> stats = Status::Internal("simulation did not run");
  oneapi::tbb::task_arena arena(static_cast<int>(common.EffectiveThreads()));
  arena.execute([&] { stats = sim::Simulate(scene, stations, simulation, *ptx, labels.get()); });
  progress.Finish();
  if (!stats.ok()) return stats.status();
  ASBUILT_RETURN_IF_ERROR(ptx->Close());
  if (labels) ASBUILT_RETURN_IF_ERROR(labels->Close());
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  if (!options.truth.empty()) {
    const sim::TruthInfo info{options.seed, options.output, options.labels};
    ASBUILT_RETURN_IF_ERROR(
        sim::WriteJsonFile(sim::TruthJson(scene, stations, *stats, info), options.truth));
  }
  if (!common.quiet) {
    sim::BeamCounters total;
    for (const sim::StationStats& s : *stats)
      total.Add(s.counters);
    // stderr: standard output may be the PTX stream itself.
    std::fprintf(stderr,
                 "simulate: %s, %zu objects, %zu scan(s), %llu points (%llu returns, %llu "
                 "outliers, %llu mixed pixels) in %.2f s (%.2f M points/s)\n",
                 scene.name.c_str(), scene.objects.size(), stations.size(),
                 static_cast<unsigned long long>(cells),
                 static_cast<unsigned long long>(total.returns),
                 static_cast<unsigned long long>(total.outliers),
                 static_cast<unsigned long long>(total.mixed_pixels), seconds,
                 seconds > 0 ? static_cast<double>(cells) / seconds / 1e6 : 0.0);
  }
  return Status::Ok();
}

}  // namespace

void AddSimulateCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<SimulateOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "simulate",
      "Simulate terrestrial laser scans of a scene as PTX, with ground truth",
      [options, &invocation]() -> Status { return RunSimulate(*options, invocation.common); });
  std::string builtin;
  for (const std::string& name : sim::BuiltinSceneNames())
    builtin += (builtin.empty() ? "" : ", ") + name;
  command
      ->add_option("--scene", options->scene,
                   "Built-in scene (" + builtin + ") or a scene JSON file (tools/README.md)")
      ->required();
  command
      ->add_option("--stations", options->stations,
                   "Number of stations to place in the scene, or a stations JSON file")
      ->capture_default_str();
  command
      ->add_option("--layout", options->layout,
                   "Where a number of stations stand: area (the scene's station area, a lattice) "
                   "or around (a circle around the scene's objects, 6 m out, the first on -y) or "
                   "survey (around, with three sphere targets between neighbouring stations)")
      ->check(CLI::IsMember({"area", "around", "survey"}))
      ->capture_default_str();
  command->add_option("--grid", options->grid,
                      "Angular grid COLSxROWS of every station (default: the scanner block's, "
                      "1440x600)");
  command->add_option("-o,--output", options->output, "Output PTX file; - for standard output")
      ->required();
  command->add_option("--truth", options->truth,
                      "Write the ground truth (objects, stations, statistics) as JSON");
  command->add_option("--labels", options->labels,
                      "Write the true object id of every cell (binary, tools/README.md)");
  command->add_option("--seed", options->seed, "Random seed: the same seed gives the same bytes")
      ->capture_default_str();
  command->add_option("--model-out", options->model_out,
                      "Write the scene's model (PLY, OBJ, OFF, STL by extension): its undamaged "
                      "solid as one closed mesh (monument-damaged), else its objects' surfaces "
                      "triangulated (hall, pipe-rack, targets; not height fields or planes)");
  command->add_option("--layers-out", options->layers_out,
                      "Write the undamaged solid's layers as closed meshes DIR/layer-K.off");
}

}  // namespace asbuilt::cli
