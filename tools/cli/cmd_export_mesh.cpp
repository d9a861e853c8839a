// `asbuilt export-mesh ARCHIVE --scan ID -o OUT`: one stitched mesh of a scan or a region of it.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "engine/mesh/mesh_export.hpp"
#include "engine/mesh/region_file.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"

namespace asbuilt::cli {
namespace {

struct ExportMeshCliOptions {
  std::string archive, scan, layer = "mesh", rect, bbox, region, frame = "scanner", output, format;
};

Result<MeshRegion> ParseRegion(const ExportMeshCliOptions& o, const ScanInfo& scan) {
  MeshRegion region;
  if (!o.rect.empty() + !o.bbox.empty() + !o.region.empty() > 1)
    return Status::InvalidArgument("give at most one of --rect, --bbox and --region");
  if (!o.region.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(RegionFile file, ReadRegionFile(o.region));
    if (file.scan != scan.id)
      return Status::BadInput(o.region + ": a region of scan " + std::to_string(file.scan) +
                              ", not of scan " + std::to_string(scan.id));
    region.vertices = std::move(file.vertices);
  }
  char tail = 0;
  if (!o.rect.empty()) {
    long v[4];
    if (std::sscanf(o.rect.c_str(), "%ld,%ld,%ld,%ld%c", &v[0], &v[1], &v[2], &v[3], &tail) != 4 ||
        v[0] < 0 || v[1] < 0 || v[2] <= v[0] || v[3] <= v[1] || v[2] > long{scan.columns} ||
        v[3] > long{scan.rows})
      return Status::InvalidArgument(
          "--rect '" + o.rect +
          "' is not u0,v0,u1,v1 with 0 <= u0 < u1 <= " + std::to_string(scan.columns) +
          " and 0 <= v0 < v1 <= " + std::to_string(scan.rows) + " (grid cells)");
    region.rect = CellRect{static_cast<std::uint32_t>(v[0]), static_cast<std::uint32_t>(v[1]),
                           static_cast<std::uint32_t>(v[2]), static_cast<std::uint32_t>(v[3])};
  }
  if (!o.bbox.empty()) {
    std::array<double, 6> b{};
    if (std::sscanf(o.bbox.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf%c", &b[0], &b[1], &b[2], &b[3], &b[4],
                    &b[5], &tail) != 6 ||
        !(b[0] <= b[3] && b[1] <= b[4] && b[2] <= b[5]))
      return Status::InvalidArgument("--bbox '" + o.bbox +
                                     "' is not xmin,ymin,zmin,xmax,ymax,zmax");
    region.box = b;
  }
  return region;
}

}  // namespace

void AddExportMeshCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<ExportMeshCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "export-mesh",
      "Write a scan's mesh (or a region of it) as one stitched PLY, OBJ or OFF mesh",
      [options, &invocation]() -> Status {
        if (options->output == "-" && options->format.empty())
          return Status::InvalidArgument("-o - needs --format ply|obj|off|stl");
        ASBUILT_ASSIGN_OR_RETURN(
            const MeshFileFormat format,
            ParseMeshFileFormat(options->format.empty() ? options->output : options->format));
        ASBUILT_ASSIGN_OR_RETURN(const CoordinateFrame frame, ParseCoordinateFrame(options->frame));
        // The store holding the scan: the archive's, or a shard of an unmerged --cluster job.
        ASBUILT_ASSIGN_OR_RETURN(const FederatedScan opened,
                                 OpenFederatedScan(options->archive, options->scan));
        const TileStore* store = &opened.store();
        const ScanInfo& scan = opened.scan();
        ASBUILT_ASSIGN_OR_RETURN(const MeshRegion region, ParseRegion(*options, scan));
        ASBUILT_ASSIGN_OR_RETURN(auto view, MeshView::Open(*store, scan, options->layer,
                                                           invocation.common.memory_bytes / 2));
        ProgressReporter progress("export-mesh", 0, "tiles", invocation.common.progress);
        ASBUILT_ASSIGN_OR_RETURN(
            const MeshExportReport report,
            ExportMesh(*view, region, frame, format, options->output, &progress));
        progress.Finish();
        if (!invocation.common.quiet && options->output != "-")
          std::printf("%s: %llu vertices, %llu triangles of scan %u %s (%llu bytes)\n",
                      options->output.c_str(), static_cast<unsigned long long>(report.vertices),
                      static_cast<unsigned long long>(report.triangles), scan.id, scan.name.c_str(),
                      static_cast<unsigned long long>(report.bytes));
        return Status::Ok();
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name")->required();
  command->add_option("--layer", options->layer, "Mesh layer")->capture_default_str();
  command->add_option("--rect", options->rect,
                      "u0,v0,u1,v1: grid cells [u0,u1) x [v0,v1) (the scan image's pixels); a "
                      "triangle is exported when its three corners lie inside");
  command->add_option("--bbox", options->bbox,
                      "xmin,ymin,zmin,xmax,ymax,zmax in the output frame; a triangle is exported "
                      "when its three corners lie inside");
  command->add_option("--region", options->region,
                      "A region file of 'asbuilt fit --save-region': its triangles");
  command->add_option("--frame", options->frame, "Coordinates in the scanner or world frame")
      ->capture_default_str();
  command->add_option("-o,--output", options->output, "Output file (.ply, .obj, .off, .stl) or -")
      ->required();
  command->add_option("--format", options->format,
                      "ply, obj, off or stl (default: from the file name)");
}

}  // namespace asbuilt::cli
