#include "algorithms/update/solid_update_run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <limits>

#include "algorithms/update/distance_field.hpp"
#include "algorithms/update/distance_layer.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_measures.hpp"
#include "algorithms/update/mesh_solid.hpp"
#include "algorithms/update/model_remesh.hpp"
#include "algorithms/update/region_layer.hpp"

namespace asbuilt {
namespace {

using Clock = std::chrono::steady_clock;

// The seconds of each stage, and the caller told as each starts.
class StageClock {
 public:
  StageClock(const SolidUpdateRun& run, std::vector<StageTime>& times) : run_(run), times_(times) {}
  void Start(std::string stage) {
    Stop();
    if (run_.on_stage) run_.on_stage(stage);
    times_.push_back({std::move(stage), 0, 0});
    start_ = Clock::now();
    cpu_start_ = std::clock();
    running_ = true;
  }
  void Stop() {
    if (!running_) return;
    times_.back().seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    times_.back().cpu_seconds = static_cast<double>(std::clock() - cpu_start_) / CLOCKS_PER_SEC;
    running_ = false;
  }

 private:
  const SolidUpdateRun& run_;
  std::vector<StageTime>& times_;
  Clock::time_point start_;
  std::clock_t cpu_start_ = 0;
  bool running_ = false;
};

// Stage 1: a model (or layer) read and checked against §3.2.2.2, its pathologies named.
Result<SolidMesh> ReadValidSolid(const std::string& path, double chordal, const char* what) {
  ASBUILT_ASSIGN_OR_RETURN(SolidMesh input, ReadSolidMesh(path, chordal));
  ASBUILT_ASSIGN_OR_RETURN(const MeshValidityReport report, CheckSolidMesh(input, {}));
  if (!report.Valid())
    return Status::BadInput(std::string(what) + " " + path +
                            " is not a valid solid mesh: " + report.Summary());
  return input;
}

std::string ScanList(const std::vector<ScanInfo>& scans) {
  std::string text;
  for (const ScanInfo& scan : scans)
    text += (text.empty() ? "" : ", ") + scan.name;
  return text;
}

// The sector must meet the model somewhere: K of a sector that does not overlap it is all
// distance, and every vertex would be "changed".
Status CheckOverlap(const SectorMesh& sector, const SolidUpdateRun& run) {
  double nearest = std::numeric_limits<double>::infinity();
  std::uint64_t near = 0;
  for (const double k : sector.k) {
    if (!std::isfinite(k)) continue;
    nearest = std::min(nearest, std::abs(k));
    near += std::abs(k) <= run.overlap_distance ? 1 : 0;
  }
  if (near > 0) return Status::Ok();
  char text[160];
  std::snprintf(text, sizeof text,
                "its nearest mesh vertex lies %.3f m from the model (more than %.3f m)", nearest,
                run.overlap_distance);
  return Status::BadInput("the sector of scan(s) " + ScanList(run.scans) +
                          " does not overlap the model " + run.model_path + ": " + text +
                          " — register it to the model first (asbuilt register --to-model)");
}

// The regions layer's parameters: equal text, equal regions.
std::string SegmentParameters(const SolidUpdateRun& run, const std::string& model_identity) {
  const SegmentRequest& r = run.segment;
  std::string text =
      "update-solid " + model_identity +
      (r.method == SegmentMethod::kThreshold ? " method=threshold" : " method=contour") +
      " band=" + std::to_string(r.contour.band) + " threshold=" + std::to_string(r.threshold) +
      " min_vertices=" + std::to_string(r.min_vertices);
  if (r.seed_threshold) text += " seed_threshold=" + std::to_string(*r.seed_threshold);
  for (const CellRect& c : r.seed_cells)
    text += " seed=" + std::to_string(c.column0) + "," + std::to_string(c.row0) + "," +
            std::to_string(c.column1) + "," + std::to_string(c.row1);
  if (run.sector.box)
    for (const double v : *run.sector.box)
      text += " box=" + std::to_string(v);
  return text;
}

Status WithStage(const Status& status, const std::string& stage) {
  return Status(status.code(), stage + ": " + status.message());
}

// No region changed the model (none segmented, none closed, none touching it): an error unless
// `allow_empty` — a run that changes nothing is most often a wrong threshold, box or registration,
// and a script must not take an unchanged H for an update; a repeated survey that finds no change
// asks for it with allow_empty and gets H = S (and its layers as they are).
Result<SolidUpdateOutcome> NothingApplied(const SolidUpdateRun& run, const TriangleMesh& model,
                                          std::vector<Layer> layers, SolidUpdateOutcome& out) {
  if (!run.allow_empty) {
    std::string why = out.regions.empty() ? "no region was segmented (no |K| component over the "
                                            "threshold, or none with enough vertices)"
                                          : "";
    for (const RegionOutcome& r : out.regions)
      why += (why.empty() ? "" : "; ") + std::string("region ") + std::to_string(r.patch.id) +
             ": " + (r.error.empty() ? "not applied" : r.error);
    return Status::BadInput(
        "update-solid: no region was applied, H would be the model unchanged (" + why +
        ") — pass --allow-empty to write it anyway");
  }
  out.h.mesh = model;
  out.h.volume_before = out.h.volume_after = SignedVolume(model);
  ASBUILT_ASSIGN_OR_RETURN(out.h.report, CheckMeshValidity(model));
  if (!layers.empty()) {
    LayeredUpdate layered;
    for (Layer& layer : layers) {
      SolidUpdate same;
      same.volume_before = same.volume_after = SignedVolume(layer.mesh);
      ASBUILT_ASSIGN_OR_RETURN(same.report, CheckMeshValidity(layer.mesh));
      same.mesh = std::move(layer.mesh);
      layered.volume_before += same.volume_before;
      layered.volume_after += same.volume_after;
      layered.layers.push_back(std::move(same));
    }
    out.layered = std::move(layered);
  }
  return std::move(out);
}

}  // namespace

Result<SolidUpdateOutcome> RunSolidUpdate(TileStore& store, const SolidUpdateRun& run) {
  if (run.scans.empty()) return Status::InvalidArgument("update-solid: no scans given");
  SolidUpdateOutcome out;
  StageClock clock(run, out.stages);

  clock.Start("1 model");
  ASBUILT_ASSIGN_OR_RETURN(SolidMesh model, ReadValidSolid(run.model_path, run.chordal, "model"));
  std::vector<Layer> layers;
  if (!run.layer_paths.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(const std::vector<std::string> paths, LayerFiles(run.layer_paths));
    for (const std::string& path : paths) {
      ASBUILT_ASSIGN_OR_RETURN(SolidMesh layer, ReadValidSolid(path, run.chordal, "layer"));
      layers.push_back({std::move(layer.mesh), std::filesystem::path(path).stem().string()});
      out.layer_names.push_back(layers.back().name);
    }
  }
  out.model_triangles = model.mesh.triangles.size();
  const std::string identity = DistanceModelIdentity(run.model_path, model, run.chordal);

  // Stage 4 first for the mesh the distances are taken to: the model, or (stage 2) the model
  // re-meshed to `remesh_edge` — exact point-to-triangle distances need no re-meshing (§4.4
  // re-meshes for its k-d tree of vertices); it is offered for finer Boolean updates.
  TriangleMesh distance_mesh = model.mesh;
  if (run.remesh_edge) {
    clock.Start("2 remesh");
    RemeshParams params;
    params.target_edge = *run.remesh_edge;
    if (!(params.target_edge > 0))
      return Status::InvalidArgument("update-solid: the remesh edge must be > 0 metres");
    Result<RemeshResult> remeshed = RemeshModel(model.mesh, params);
    if (!remeshed.ok()) return WithStage(remeshed.status(), "remesh");
    distance_mesh = std::move(remeshed).value().mesh;
  }
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<DistanceModel> tree,
                           DistanceModel::Build(distance_mesh));
  for (const ScanInfo& scan : run.scans) {
    clock.Start("4 distance " + scan.name);
    DistanceLayerOptions options;
    options.model_parameters = identity;
    options.memory_bytes = run.memory_bytes;
    options.cache_bytes = run.memory_bytes / 4;
    options.cancel = run.cancel;
    options.progress = run.on_tiles;
    Result<DistanceLayerReport> written = WriteDistanceLayer(store, scan, *tree, options);
    if (!written.ok()) return WithStage(written.status(), "distance (scan " + scan.name + ")");
  }

  clock.Start("5 segment");
  SectorMeshOptions sector_options = run.sector;
  sector_options.cache_bytes = run.memory_bytes / 4;
  ASBUILT_ASSIGN_OR_RETURN(const SectorMesh sector,
                           ReadSectorMesh(store, run.scans, sector_options));
  out.sector_vertices = sector.size();
  out.sector_triangles = sector.mesh.triangles.size();
  ASBUILT_RETURN_IF_ERROR(CheckOverlap(sector, run));
  Result<Segmentation> segmented = SegmentSector(sector, run.segment);
  // A threshold that finds no component over it is "no change" when that is allowed.
  if (!segmented.ok() && run.allow_empty && run.segment.seed_cells.empty() &&
      segmented.status().code() == StatusCode::kBadInput)
    return NothingApplied(run, model.mesh, std::move(layers), out);
  if (!segmented.ok()) return WithStage(segmented.status(), "segment");
  out.dropped_components = segmented->dropped_components;
  out.overlapping_vertices = segmented->overlapping;
  ASBUILT_ASSIGN_OR_RETURN(std::vector<RegionPatch> patches,
                           ExtractRegionMesh(sector, segmented->region));
  RegionLayerOptions layer_options;
  layer_options.parameters = SegmentParameters(run, identity);
  layer_options.memory_bytes = run.memory_bytes;
  layer_options.cancel = run.cancel;
  layer_options.progress = run.on_tiles;
  for (const ScanInfo& scan : run.scans) {
    Result<RegionLayerReport> written =
        WriteRegionLayer(store, scan, sector, segmented->region, layer_options);
    if (!written.ok()) return WithStage(written.status(), "regions layer (scan " + scan.name + ")");
  }

  clock.Start("6 close");
  std::vector<UpdateRegion> regions;
  std::vector<std::size_t> applied;  // out.regions index of each of `regions`
  for (RegionPatch& patch : patches) {
    const std::string name =
        "region " + std::to_string(patch.id) + " (" + std::string(RegionSideName(patch.side)) + ")";
    RegionOutcome outcome;
    CloseParams close = run.close;
    for (const ScanInfo& scan : run.scans)
      if (scan.id == patch.scan) close.station = Vec3{scan.pose[3], scan.pose[7], scan.pose[11]};
    Result<ClosedRegion> closed = CloseRegion(patch.mesh, patch.side, close, tree.get());
    patch.mesh = {};  // the patch's counts stay
    outcome.patch = std::move(patch);
    if (!closed.ok()) {
      if (!run.skip_failed_regions) return WithStage(closed.status(), "close " + name);
      outcome.error = closed.status().message();
      out.regions.push_back(std::move(outcome));
      continue;
    }
    outcome.closing = closed->report;
    regions.push_back({std::move(closed).value().mesh, outcome.patch.side, name});
    applied.push_back(out.regions.size());
    out.regions.push_back(std::move(outcome));
  }

  clock.Start("7 mesh to solid");
  for (std::size_t i = 0; i < regions.size(); ++i) {
    Result<MeshSolid> solid = MeshToSolid(regions[i].mesh);
    if (!solid.ok()) return WithStage(solid.status(), "mesh to solid, " + regions[i].name);
    out.regions[applied[i]].solid_faces = solid->faces;
  }
  if (regions.empty()) return NothingApplied(run, model.mesh, std::move(layers), out);

  clock.Start("8 boolean");
  // Regions left out when asked to: those the Boolean finds untouched or fails on (its reason).
  SolidUpdateOptions boolean = run.boolean;
  boolean.skip_untouched = boolean.skip_untouched || run.skip_failed_regions;
  boolean.skip_failed = boolean.skip_failed || run.skip_failed_regions;
  Result<SolidUpdate> h = UpdateSolid(model.mesh, regions, boolean);
  if (!h.ok()) return WithStage(h.status(), "boolean");
  out.h = std::move(h).value();
  // The layers are cut by the regions H took, and only by them.
  std::vector<UpdateRegion> taken;
  for (std::size_t i = 0; i < regions.size() && i < out.h.regions.size(); ++i) {
    RegionOutcome& outcome = out.regions[applied[i]];
    outcome.change = out.h.regions[i];
    if (outcome.change.touched) {
      taken.push_back(regions[i]);
      continue;
    }
    outcome.error = outcome.change.error.empty()
                        ? "boolean: it does not touch the model (or changes no volume): left out"
                        : "boolean: " + outcome.change.error + ": left out";
  }
  if (taken.empty()) return NothingApplied(run, model.mesh, std::move(layers), out);
  if (!layers.empty()) {
    clock.Start("8 layers");
    boolean.skip_failed = false;  // a layer the Boolean fails on fails the run: layers must add up
    Result<LayeredUpdate> layered = UpdateLayers(layers, taken, boolean);
    if (!layered.ok()) return WithStage(layered.status(), "layers");
    ASBUILT_RETURN_IF_ERROR(CheckLayersMakeUp(*layered, out.h.volume_after));
    out.layered = std::move(layered).value();
  }
  for (UpdateRegion& region : taken)
    out.closed.push_back(std::move(region.mesh));
  clock.Stop();
  return out;
}

}  // namespace asbuilt
