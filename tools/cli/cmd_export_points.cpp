// `asbuilt export-points ARCHIVE --scan ID|NAME -o OUT`: stored points back out.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "engine/points/point_export.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"

namespace asbuilt::cli {
namespace {

struct ExportCliOptions {
  std::string archive, scan, layer = "points", frame = "scanner", output, format;
  bool keep_flagged = false, pcd_double = false;
};

// float32 holds 24 bits: past this a PCD's coordinates lose what a scan measures.
constexpr double kFloat32Warning = 1e-3;

// What the export left out, and what float32 cost a PCD: said on standard error, so that a
// cloud written to standard output stays clean.
void Explain(const PointExportReport& report, const PointExportOptions& exported) {
  if (report.flagged_left)
    std::fprintf(stderr,
                 "%llu points flagged as outliers by smoothing left out; --keep-flagged keeps "
                 "them\n",
                 static_cast<unsigned long long>(report.flagged_left));
  if (report.float32_error > kFloat32Warning)
    std::fprintf(stderr,
                 "warning: PCD float32 x y z moved points by up to %.1f mm at this extent; "
                 "--pcd-double writes float64%s\n",
                 report.float32_error * 1e3,
                 exported.frame == CoordinateFrame::kWorld
                     ? ", --frame scanner keeps coordinates small"
                     : "");
}

}  // namespace

void AddExportPointsCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<ExportCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "export-points", "Write a scan's points as PLY, XYZ, PCD, LAS 1.4 or E57",
      [options, &invocation]() -> Status {
        PointExportOptions exported;
        exported.layer = options->layer;
        exported.output = options->output;
        exported.keep_flagged = options->keep_flagged;
        exported.pcd_double = options->pcd_double;
        if (options->output == "-" && options->format.empty())
          return Status::InvalidArgument("-o - needs --format ply|xyz|pcd");
        ASBUILT_ASSIGN_OR_RETURN(
            exported.format,
            ParsePointFileFormat(options->format.empty() ? options->output : options->format));
        if (options->output == "-" &&
            (exported.format == PointFileFormat::kLas || exported.format == PointFileFormat::kE57))
          return Status::InvalidArgument(
              "-o - takes ply, xyz or pcd: LAS and E57 complete their headers at the end and "
              "need a regular file");
        if (exported.keep_flagged && exported.layer != "smoothed")
          return Status::InvalidArgument("--keep-flagged applies to --layer smoothed only");
        if (exported.pcd_double && exported.format != PointFileFormat::kPcd)
          return Status::InvalidArgument("--pcd-double applies to PCD output only");
        ASBUILT_ASSIGN_OR_RETURN(exported.frame, ParseCoordinateFrame(options->frame));
        // The store holding the scan: the archive's, or a shard of an unmerged --cluster job.
        ASBUILT_ASSIGN_OR_RETURN(const FederatedScan opened,
                                 OpenFederatedScan(options->archive, options->scan));
        const TileStore* store = &opened.store();
        const ScanInfo& scan = opened.scan();
        ProgressReporter progress("export", 0, "tiles", invocation.common.progress);
        PointExportReport report;
        ASBUILT_ASSIGN_OR_RETURN(std::uint64_t points,
                                 ExportPoints(*store, scan, exported, &progress, &report));
        progress.Finish();
        Explain(report, exported);
        if (!invocation.common.quiet && options->output != "-")
          std::printf("%s: %llu points of scan %u %s\n", options->output.c_str(),
                      static_cast<unsigned long long>(points), scan.id, scan.name.c_str());
        return Status::Ok();
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name")->required();
  command
      ->add_option("--layer", options->layer,
                   "Layer to export: points, smoothed (flagged outliers left out), normals, "
                   "labels (the primitive id detect gave each point)")
      ->capture_default_str();
  command->add_flag("--keep-flagged", options->keep_flagged,
                    "smoothed: keep the points smoothing flagged as outliers (at their raw "
                    "positions)");
  command->add_flag("--pcd-double", options->pcd_double,
                    "PCD: x y z as float64 (F8); the default float32 is what PCL's point types "
                    "and Open3D read, exact to ~1 mm up to 16 km from the frame's origin");
  command->add_option("--frame", options->frame, "Coordinates in the scanner or world frame")
      ->capture_default_str();
  command
      ->add_option("-o,--output", options->output,
                   "Output file (.ply, .xyz, .pcd, .las, .e57) or - for stdout (ply, xyz, pcd)")
      ->required();
  command->add_option("--format", options->format,
                      "ply, xyz, pcd, las or e57 (default: from the file name)");
}

}  // namespace asbuilt::cli
