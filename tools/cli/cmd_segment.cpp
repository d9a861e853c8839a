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
#include "algorithms/update/region_layer.hpp"
#include "algorithms/update/region_mesh.hpp"
#include "algorithms/update/sector_mesh.hpp"
#include "engine/formats/mesh_file_writer.hpp"
#include "engine/formats/output_file.hpp"
#include "engine/mesh/region_file.hpp"
#include "engine/run/archive_lock.hpp"
#include "engine/run/progress.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/interrupt.hpp"

namespace asbuilt::cli {
namespace {

struct SegmentCliOptions {
  std::string archive, method = "contour", rect, bbox, regions_out;
  std::vector<std::string> scans, seed_pixels, boxes;
  std::optional<double> threshold;
  double band = 0.1;
  std::uint32_t min_vertices = 20, max_iterations = 1000;
  bool json = false;
};

Result<std::array<long, 4>> ParseInts(const std::string& text, int count, const char* flag) {
  std::array<long, 4> v{};
  char tail = 0;
  const int read = count == 2 ? std::sscanf(text.c_str(), "%ld,%ld%c", &v[0], &v[1], &tail)
                              : std::sscanf(text.c_str(), "%ld,%ld,%ld,%ld%c", &v[0], &v[1], &v[2],
                                            &v[3], &tail);
  if (read != count)
    return Status::InvalidArgument(std::string(flag) + " '" + text + "' is not " +
                                   (count == 2 ? "U,V" : "U0,V0,U1,V1") + " (grid cells)");
  return v;
}

// A rectangle of cells inside the scan's grid, from U0,V0,U1,V1 or a pixel U,V.
Result<CellRect> ParseCells(const std::string& text, bool pixel, const ScanInfo& scan,
                            const char* flag) {
  ASBUILT_ASSIGN_OR_RETURN(const auto v, ParseInts(text, pixel ? 2 : 4, flag));
  const long u0 = v[0], v0 = v[1], u1 = pixel ? v[0] + 1 : v[2], v1 = pixel ? v[1] + 1 : v[3];
  if (u0 < 0 || v0 < 0 || u1 <= u0 || v1 <= v0 || u1 > long{scan.columns} || v1 > long{scan.rows})
    return Status::InvalidArgument(std::string(flag) + " '" + text + "' lies outside scan " +
                                   scan.name + "'s " + std::to_string(scan.columns) + " × " +
                                   std::to_string(scan.rows) + " cells");
  return CellRect{static_cast<std::uint32_t>(u0), static_cast<std::uint32_t>(v0),
                  static_cast<std::uint32_t>(u1), static_cast<std::uint32_t>(v1)};
}

Result<SectorMeshOptions> SectorOptions(const SegmentCliOptions& o, const ScanInfo& first) {
  SectorMeshOptions sector;
  if (!o.rect.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(sector.rect, ParseCells(o.rect, false, first, "--rect"));
  }
  if (!o.bbox.empty()) {
    std::array<double, 6> b{};
    char tail = 0;
    if (std::sscanf(o.bbox.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf%c", &b[0], &b[1], &b[2], &b[3], &b[4],
                    &b[5], &tail) != 6 ||
        !(b[0] <= b[3] && b[1] <= b[4] && b[2] <= b[5]))
      return Status::InvalidArgument("--bbox '" + o.bbox +
                                     "' is not xmin,ymin,zmin,xmax,ymax,zmax (world, metres)");
    sector.box = b;
  }
  return sector;
}

std::string Parameters(const SegmentCliOptions& o, const ContourParams& p, double threshold) {
  std::string text = "method=" + o.method + " band=" + std::to_string(p.band) +
                     " threshold=" + std::to_string(threshold) + " rect=" + o.rect +
                     " bbox=" + o.bbox + " min_vertices=" + std::to_string(o.min_vertices) +
                     " max_iterations=" + std::to_string(o.max_iterations) + " scans=";
  for (const auto& s : o.scans)
    text += s + ";";
  for (const auto& s : o.seed_pixels)
    text += " pixel=" + s;
  for (const auto& s : o.boxes)
    text += " box=" + s;
  return text;
}

Status WritePatch(const RegionPatch& patch, const std::string& path) {
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<OutputFile> out, OutputFile::Open(path));
  MeshFileWriter writer(*out, MeshFileFormat::kOff,
                        "region " + std::to_string(patch.id) + " (" +
                            std::string(RegionSideName(patch.side)) +
                            ") written by asbuilt segment",
                        5);
  ASBUILT_RETURN_IF_ERROR(writer.Begin(patch.mesh.vertices.size(), patch.mesh.triangles.size()));
  for (const Vec3& v : patch.mesh.vertices)
    ASBUILT_RETURN_IF_ERROR(writer.Vertex(v, 0.0f));
  for (const auto& t : patch.mesh.triangles)
    ASBUILT_RETURN_IF_ERROR(writer.Face(t[0], t[1], t[2]));
  return out->Commit();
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

Result<Segmentation> Segment(const SegmentCliOptions& o, const SectorMesh& sector,
                             const std::vector<ScanInfo>& scans, const ContourParams& params,
                             double threshold) {
  if (o.method == "threshold") return SegmentByThreshold(sector, threshold, o.min_vertices);
  std::vector<std::vector<std::uint32_t>> seeds;
  for (const std::string& pixel : o.seed_pixels) {
    ASBUILT_ASSIGN_OR_RETURN(const CellRect cell,
                             ParseCells(pixel, true, scans[0], "--seed-pixel"));
    seeds.push_back(VerticesInCells(sector, scans[0].id, cell));
    if (seeds.back().empty())
      return Status::BadInput("--seed-pixel " + pixel + ": the cell has no mesh vertex in the " +
                              "sector (no return, or outside --rect/--bbox)");
  }
  for (const std::string& box : o.boxes) {
    ASBUILT_ASSIGN_OR_RETURN(const CellRect cells, ParseCells(box, false, scans[0], "--box"));
    seeds.push_back(VerticesInCells(sector, scans[0].id, cells));
    if (seeds.back().empty())
      return Status::BadInput("--box " + box + ": no mesh vertex of the sector in it");
  }
  if (o.threshold) {
    std::uint64_t dropped = 0;
    auto components = ThresholdComponents(sector, threshold, o.min_vertices, &dropped);
    if (components.empty())
      return Status::BadInput("--threshold " + std::to_string(threshold) + ": no set of " +
                              std::to_string(o.min_vertices) + " or more connected vertices has " +
                              "|K| above it (" + std::to_string(dropped) + " smaller ones)");
    for (auto& c : components)
      seeds.push_back(std::move(c));
  }
  if (seeds.empty())
    return Status::InvalidArgument(
        "give a seed: --seed-pixel U,V, --box U0,V0,U1,V1 or "
        "--threshold K (or --method threshold)");
  return SegmentByContour(sector, seeds, params);
}

Status RunSegment(const SegmentCliOptions& o, const CommonOptions& common) {
  if (o.method != "contour" && o.method != "threshold")
    return Status::InvalidArgument("--method '" + o.method + "' is not contour or threshold");
  if (!(o.band > 0)) return Status::InvalidArgument("--band must be > 0 metres");
  const auto start = std::chrono::steady_clock::now();
  ASBUILT_ASSIGN_OR_RETURN(ArchiveLock lock, ArchiveLock::Acquire(o.archive, "segment"));
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(o.archive, {}));
  ASBUILT_ASSIGN_OR_RETURN(const auto all, ReadScans(*store));
  std::vector<ScanInfo> scans;
  for (const std::string& id : o.scans) {
    ASBUILT_ASSIGN_OR_RETURN(scans.emplace_back(), FindScan(all, id));
  }
  ASBUILT_ASSIGN_OR_RETURN(SectorMeshOptions sector_options, SectorOptions(o, scans[0]));
  sector_options.cache_bytes = common.memory_bytes / 4;
  ASBUILT_ASSIGN_OR_RETURN(const SectorMesh sector, ReadSectorMesh(*store, scans, sector_options));
  const auto read = std::chrono::steady_clock::now();

  ContourParams params;
  params.band = o.band;
  params.max_iterations = o.max_iterations;
  params = ResolveParams(sector.mesh, params);
  // Without --threshold the baseline cuts where the contour's force is half: f_ex = 0.5.
  const double threshold = o.threshold.value_or(std::pow(0.14 / 0.86, 1 / params.alpha) * o.band);
  ASBUILT_ASSIGN_OR_RETURN(const Segmentation seg, Segment(o, sector, scans, params, threshold));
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
      {"method", o.method},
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
      {"seconds",
       {{"read", seconds(start, read)},
        {"segment", seconds(read, segmented)},
        {"write", seconds(segmented, done)}}}};
  if (o.json) {
    std::printf("%s\n", document.dump(1).c_str());
  } else if (!common.quiet) {
    std::printf("sector: %zu vertices, %zu triangles (read in %.2f s); %s: %zu regions in %.2f s\n",
                sector.size(), sector.mesh.triangles.size(), seconds(start, read), o.method.c_str(),
                patches.size(), seconds(read, segmented));
    for (const auto& r : regions)
      std::printf("  region %u: %llu vertices, %.4f m², mean K %.1f mm, peak K %.1f mm, %s%s\n",
                  r["id"].get<std::uint32_t>(),
                  static_cast<unsigned long long>(r["vertices"].get<std::uint64_t>()),
                  r["area_m2"].get<double>(), r["mean_k"].get<double>() * 1e3,
                  r["peak_k"].get<double>() * 1e3, r["side"].get<std::string>().c_str(),
                  o.method == "contour" && !r["converged"].get<bool>()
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
  command->add_option("--seed-pixel", o->seed_pixels,
                      "Start a contour at grid cell U,V of the first scan (repeatable)");
  command->add_option("--box", o->boxes,
                      "Start a contour from the cells U0,V0,U1,V1 of the first scan (repeatable)");
  command->add_option("--threshold", o->threshold,
                      "Start a contour from every connected set of |K| > K metres; the "
                      "threshold method's cut (default: where f_ex = 0.5, 0.546 × --band)");
  command->add_option("--method", o->method, "contour (default) or threshold (the baseline)");
  command->add_option("--band", o->band,
                      "The band of K that is error, not change, metres: it maps onto f_ex "
                      "0..0.86 (seed 001 §4.5; default 0.1)");
  command->add_option("--rect", o->rect, "The sector: cells u0,v0,u1,v1 of each scan");
  command->add_option("--bbox", o->bbox,
                      "The sector: a world box xmin,ymin,zmin,xmax,ymax,zmax (metres)");
  command->add_option("--min-vertices", o->min_vertices,
                      "Threshold components smaller than this are dropped (default 20)");
  command->add_option("--max-iterations", o->max_iterations,
                      "Contour steps at most (default 1000)");
  command->add_option("--regions-out", o->regions_out,
                      "Write DIR/region-N.off patches and DIR/region-N-scan-S.asbreg region files");
  command->add_flag("--json", o->json, "Print the report as JSON");
}

}  // namespace asbuilt::cli
