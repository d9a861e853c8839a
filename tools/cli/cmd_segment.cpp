// `asbuilt segment ARCHIVE --scan ID... [--seed-pixel U,V | --box U0,V0,U1,V1 | --threshold K]
// [--method contour|threshold] [--band M] [--rect u0,v0,u1,v1 | --bbox xmin,...,zmax]
// [--regions-out DIR] [--json]`: stage 5 of the solid update (seed 001 §4.5). The scans' mesh
// with its distance field K (algorithms/update/sector_mesh.hpp) is segmented by the discrete
// contour from the seeds given, or by the threshold baseline (discrete_contour.hpp); the regions
// are written as each scan's `regions` layer (region_layer.hpp) and printed per region —
// vertices, area, mean and peak K, the side (removed / added) — and, with --regions-out, written
// as patches DIR/region-N.off with DIR/region-N-scan-S.asbreg for `export-mesh --region`.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>

#include "algorithms/update/discrete_contour.hpp"
#include "algorithms/update/mesh_output.hpp"
#include "algorithms/update/region_layer.hpp"
#include "algorithms/update/region_mesh.hpp"
#include "algorithms/update/sector_mesh.hpp"
#include "algorithms/update/segment_request.hpp"
#include "engine/mesh/region_file.hpp"
#include "engine/run/archive_lock.hpp"
#include "engine/run/progress.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"
#include "tools/cli/interrupt.hpp"
#include "tools/cli/segment_options.hpp"

namespace asbuilt::cli {
namespace {

struct SegmentCliOptions {
  std::string archive, regions_out;
  std::vector<std::string> scans;
  SegmentOptions segment;
  bool json = false;
};

std::string Parameters(const SegmentCliOptions& o, const ContourParams& p, double threshold) {
  std::string text = "method=" + o.segment.method + " band=" + std::to_string(p.band) +
                     " threshold=" + std::to_string(threshold) + " rect=" + o.segment.rect +
                     " bbox=" + o.segment.bbox +
                     " min_vertices=" + std::to_string(o.segment.min_vertices) +
                     " max_iterations=" + std::to_string(o.segment.max_iterations) + " scans=";
  for (const auto& s : o.scans)
    text += s + ";";
  for (const auto& s : o.segment.seed_pixels)
    text += " pixel=" + s;
  for (const auto& s : o.segment.boxes)
    text += " box=" + s;
  return text;
}

Status WritePatch(const RegionPatch& patch, const std::string& path) {
  return WriteSolidMesh(patch.mesh, path,
                        "region " + std::to_string(patch.id) + " (" +
                            std::string(RegionSideName(patch.side)) +
                            ") written by asbuilt segment",
                        5);
}

// DIR/region-N.off and, per scan the region touches, DIR/region-N-scan-S.asbreg.
Status WriteRegionsOut(const std::string& dir, const SectorMesh& sector, const Segmentation& seg,
                       const std::vector<RegionPatch>& patches) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) return Status::IoError(dir + ": " + error.message());
  for (const RegionPatch& patch : patches) {
    const std::string base =
        (std::filesystem::path(dir) / ("region-" + std::to_string(patch.id))).string();
    ASBUILT_RETURN_IF_ERROR(WritePatch(patch, base + ".off"));
    std::map<std::uint32_t, RegionFile> files;
    for (std::uint32_t v = 0; v < sector.size(); ++v)
      if (seg.region[v] == patch.id) {
        files[sector.scan[v]].scan = sector.scan[v];
        files[sector.scan[v]].vertices.push_back(sector.handle[v]);
      }
    for (const auto& [scan, file] : files)
      ASBUILT_RETURN_IF_ERROR(
          WriteRegionFile(base + "-scan-" + std::to_string(scan) + ".asbreg", file));
  }
  return Status::Ok();
}

Status RunSegment(const SegmentCliOptions& o, const CommonOptions& common) {
  const auto start = std::chrono::steady_clock::now();
  ASBUILT_ASSIGN_OR_RETURN(ArchiveLock lock, ArchiveLock::Acquire(o.archive, "segment"));
  ASBUILT_RETURN_IF_ERROR(RequireMergedArchive(o.archive, "segment"));
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(o.archive, {}));
  ASBUILT_ASSIGN_OR_RETURN(const auto all, ReadScans(*store));
  std::vector<ScanInfo> scans;
  for (const std::string& id : o.scans) {
    ASBUILT_ASSIGN_OR_RETURN(scans.emplace_back(), FindScan(all, id));
  }
  ASBUILT_ASSIGN_OR_RETURN(SectorMeshOptions sector_options, SectorOptions(o.segment, scans[0]));
  ASBUILT_ASSIGN_OR_RETURN(const SegmentRequest request, MakeSegmentRequest(o.segment, scans[0]));
  sector_options.cache_bytes = common.memory_bytes / 4;
  ASBUILT_ASSIGN_OR_RETURN(const SectorMesh sector, ReadSectorMesh(*store, scans, sector_options));
  const auto read = std::chrono::steady_clock::now();

  const ContourParams params = ResolveParams(sector.mesh, request.contour);
  const double threshold = request.threshold;
  ASBUILT_ASSIGN_OR_RETURN(const Segmentation seg, SegmentSector(sector, request));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<RegionPatch> patches,
                           ExtractRegionMesh(sector, seg.region));
  const auto segmented = std::chrono::steady_clock::now();

  const InterruptFlag interrupt;
  RegionLayerOptions layer;
  layer.parameters = Parameters(o, params, threshold);
  layer.memory_bytes = common.memory_bytes;
  layer.cancel = interrupt.flag();
  for (const ScanInfo& scan : scans) {
    ProgressReporter progress("regions " + scan.name, 0, "tiles", common.progress, stderr);
    layer.progress = [&](std::uint64_t, std::uint64_t total) {
      progress.SetTotal(total);
      progress.Advance(1);
    };
    const auto written = WriteRegionLayer(*store, scan, sector, seg.region, layer);
    progress.Finish();
    if (!written.ok()) return written.status();
  }
  if (!o.regions_out.empty())
    ASBUILT_RETURN_IF_ERROR(WriteRegionsOut(o.regions_out, sector, seg, patches));
  const auto seconds = [](auto a, auto b) { return std::chrono::duration<double>(b - a).count(); };
  const auto done = std::chrono::steady_clock::now();

  nlohmann::json regions = nlohmann::json::array();
  for (std::size_t i = 0; i < patches.size(); ++i) {
    const RegionPatch& p = patches[i];
    const SegmentedRegion* r = nullptr;
    for (const auto& s : seg.regions)
      if (s.id == p.id) r = &s;
    regions.push_back({{"id", p.id},
                       {"vertices", p.vertices},
                       {"triangles", p.mesh.triangles.size()},
                       {"area_m2", p.area},
                       {"mean_k", p.mean_k},
                       {"peak_k", p.peak_k},
                       {"side", RegionSideName(p.side)},
                       {"iterations", r != nullptr ? r->iterations : 0},
                       {"converged", r != nullptr && r->converged}});
  }
  const nlohmann::json document = {
      {"archive", o.archive},
      {"method", o.segment.method},
      {"sector", {{"vertices", sector.size()}, {"triangles", sector.mesh.triangles.size()}}},
      {"parameters",
       {{"alpha", params.alpha},
        {"band", params.band},
        {"k_scale", params.k_scale},
        {"beta", params.beta},
        {"tau", params.tau},
        {"threshold", threshold}}},
      {"regions", regions},
      {"overlapping_vertices", seg.overlapping},
      {"dropped_components", seg.dropped_components},
      {"seconds",
       {{"read", seconds(start, read)},
        {"segment", seconds(read, segmented)},
        {"write", seconds(segmented, done)}}}};
  if (o.json) {
    std::printf("%s\n", document.dump(1).c_str());
  } else if (!common.quiet) {
    std::printf("sector: %zu vertices, %zu triangles (read in %.2f s); %s: %zu regions in %.2f s\n",
                sector.size(), sector.mesh.triangles.size(), seconds(start, read),
                o.segment.method.c_str(), patches.size(), seconds(read, segmented));
    if (seg.dropped_components > 0 || seg.overlapping > 0)
      std::printf(
          "  %llu components under --min-vertices left out, %llu vertices in two regions "
          "given to the first\n",
          static_cast<unsigned long long>(seg.dropped_components),
          static_cast<unsigned long long>(seg.overlapping));
    for (const auto& r : regions)
      std::printf("  region %u: %llu vertices, %.4f m², mean K %.1f mm, peak K %.1f mm, %s%s\n",
                  r["id"].get<std::uint32_t>(),
                  static_cast<unsigned long long>(r["vertices"].get<std::uint64_t>()),
                  r["area_m2"].get<double>(), r["mean_k"].get<double>() * 1e3,
                  r["peak_k"].get<double>() * 1e3, r["side"].get<std::string>().c_str(),
                  o.segment.method == "contour" && !r["converged"].get<bool>()
                      ? " (stopped at --max-iterations)"
                      : "");
    std::printf("layer 'regions' written for %zu scan(s)%s\n", scans.size(),
                o.regions_out.empty() ? "" : (", patches in " + o.regions_out).c_str());
  }
  return Status::Ok();
}

}  // namespace

void AddSegmentCommand(CLI::App& app, Invocation& invocation) {
  auto o = std::make_shared<SegmentCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "segment",
      "Segment the changed regions of scans' meshes by their distance field K (seed 001 §4.5: "
      "the discrete contour, or the threshold baseline) into the layer 'regions'",
      [o, &invocation]() -> Status { return RunSegment(*o, invocation.common); });
  command->add_option("archive", o->archive, "Archive directory")->required();
  command
      ->add_option("--scan", o->scans,
                   "Scan id or name, repeatable (needs 'asbuilt mesh' "
                   "and 'asbuilt distance')")
      ->required();
  AddSegmentOptions(command, o->segment);
  command->add_option("--regions-out", o->regions_out,
                      "Write DIR/region-N.off patches and DIR/region-N-scan-S.asbreg region files");
  command->add_flag("--json", o->json, "Print the report as JSON");
}

}  // namespace asbuilt::cli
