#include "tools/cli/plane_source.hpp"

#include <chrono>
#include <cstdio>

#include "algorithms/registration/model_planes.hpp"
#include "algorithms/registration/registration_json.hpp"
#include "engine/formats/mesh_file_reader.hpp"
#include "engine/formats/output_file.hpp"
#include "engine/run/progress.hpp"
#include "storage/archive_meta.hpp"
#include "tools/cli/federated_scan.hpp"
#include "tools/cli/interrupt.hpp"

namespace asbuilt::cli {

void AddPlaneSourceOptions(CLI::App& command, PlaneSourceOptions& o) {
  command.add_option("archive", o.archive, "Archive directory (with --scan)");
  command.add_option("--scan", o.scan, "Scan id or name (needs its 'normals' layer)");
  command.add_option("--mesh", o.mesh, "A mesh file instead: .obj, .off, .ply or .stl");
  command.add_option("--model", o.model, "A STEP model instead: its planar faces");
  command.add_option("--p-t", o.p_t,
                     "p_T, degrees two normals of one plane may differ by (8; models 3)");
  command.add_option("--o-t", o.o_t,
                     "o_T, degrees p - q keeps at least from the normals (80; models 85)");
  command.add_option("--n-r", o.n_r, "N_r, the smallest cluster kept, points (100; models 200)");
  command.add_option("--k-t", o.k_t, "k_T, the least planarity confidence k_p of a point (0.9)");
  command.add_option("--merge-distance", o.merge_distance,
                     "Metres clusters of one plane may differ in offset (0.02)");
  command.add_option("--support-cell", o.support_cell,
                     "Metres, the voxel side of each plane's support (0.05)");
}

namespace {

GaussMapOptions OptionsOf(const PlaneSourceOptions& o, GaussMapOptions options) {
  if (o.p_t) options.p_t_degrees = *o.p_t;
  if (o.o_t) options.o_t_degrees = *o.o_t;
  if (o.n_r) options.n_r = *o.n_r;
  if (o.k_t) options.k_t = *o.k_t;
  if (o.merge_distance) options.merge_distance = *o.merge_distance;
  if (o.support_cell) options.support_cell = *o.support_cell;
  return options;
}

}  // namespace

Result<FoundPlanes> FindPlanesOf(const PlaneSourceOptions& o, const CommonOptions& common) {
  const int sources = (!o.scan.empty() || !o.archive.empty()) + !o.mesh.empty() + !o.model.empty();
  if (sources != 1)
    return Status::InvalidArgument(
        "name one source: ARCHIVE --scan ID, --mesh FILE or --model FILE");
  const auto start = std::chrono::steady_clock::now();
  FoundPlanes found;
  found.options = OptionsOf(o, o.model.empty() ? GaussMapOptions{} : GaussMapOptions::ForModels());
  ASBUILT_RETURN_IF_ERROR(CheckGaussMapOptions(found.options));  // before reading anything
  if (!o.model.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(found.planes, FindStepPlanes(o.model, found.options));
    found.source = {{"model", o.model}, {"frame", "model"}};
  } else if (!o.mesh.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(const MeshFileData mesh, ReadMeshFile(o.mesh));
    ASBUILT_ASSIGN_OR_RETURN(found.planes,
                             FindMeshModelPlanes(mesh.vertices, mesh.triangles, found.options));
    found.source = {{"mesh", o.mesh},
                    {"frame", "mesh"},
                    {"vertices", mesh.vertices.size()},
                    {"triangles", mesh.triangles.size()}};
  } else {
    if (o.archive.empty() || o.scan.empty())
      return Status::InvalidArgument("a scan needs both ARCHIVE and --scan ID");
    ASBUILT_ASSIGN_OR_RETURN(const FederatedScan opened, OpenFederatedScan(o.archive, o.scan));
    const TileStore& store = opened.store();
    const ScanInfo& scan = opened.scan();
    ProgressReporter progress("planes", 0, "tiles", common.progress, stderr, "points");
    const InterruptFlag interrupt;
    ASBUILT_ASSIGN_OR_RETURN(
        found.planes, FindScanPlanes(store, scan, found.options, common.memory_bytes, &progress,
                                     interrupt.flag()));
    progress.Finish();
    found.source = {
        {"archive", o.archive}, {"scan", scan.name}, {"scan_id", scan.id}, {"frame", "scanner"}};
  }
  found.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return found;
}

nlohmann::json PlanesDocument(const FoundPlanes& found) {
  const GaussMapPlanes& p = found.planes;
  const GaussMapOptions& o = found.options;
  return {{"source", found.source},
          {"parameters",
           {{"p_t_degrees", o.p_t_degrees},
            {"o_t_degrees", o.o_t_degrees},
            {"n_r", o.n_r},
            {"k_t", o.k_t},
            {"merge_distance", o.merge_distance},
            {"support_cell", o.support_cell}}},
          {"planes", PlanesJson(p.planes)},
          {"stats",
           {{"points", p.points},
            {"below_k_t", p.below_k_t},
            {"clusters", p.clusters},
            {"discarded_clusters", p.discarded_clusters},
            {"discarded_points", p.discarded_points},
            {"merged", p.merged},
            {"tiles_read", p.tiles_read},
            {"seconds", found.seconds}}}};
}

Result<std::unique_ptr<OutputFile>> OpenDocumentOutput(const std::string& output) {
  if (output.empty()) return std::unique_ptr<OutputFile>();
  return OutputFile::Open(output);
}

Status EmitDocument(const nlohmann::json& document, std::unique_ptr<OutputFile> out,
                    const std::string& output, bool json, const CommonOptions& common,
                    const std::function<void()>& summary) {
  if (out) {
    ASBUILT_RETURN_IF_ERROR(out->Write(document.dump(1) + "\n"));
    ASBUILT_RETURN_IF_ERROR(out->Commit());
  }
  if (output == "-") return Status::Ok();  // already printed
  if (json) {
    std::printf("%s\n", document.dump(1).c_str());
  } else if (!common.quiet) {
    summary();
  }
  return Status::Ok();
}

}  // namespace asbuilt::cli
