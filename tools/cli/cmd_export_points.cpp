// `asbuilt export-points ARCHIVE --scan ID|NAME -o OUT`: stored points back out.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "engine/points/point_export.hpp"
#include "tools/cli/commands.hpp"

namespace asbuilt::cli {
namespace {

struct ExportCliOptions {
  std::string archive, scan, layer = "points", frame = "scanner", output, format;
};

}  // namespace

void AddExportPointsCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<ExportCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "export-points", "Write a scan's points as PLY, XYZ, PCD, LAS 1.4 or E57",
      [options, &invocation]() -> Status {
        PointExportOptions exported;
        exported.layer = options->layer;
        exported.output = options->output;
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
        ASBUILT_ASSIGN_OR_RETURN(exported.frame, ParseCoordinateFrame(options->frame));
        StoreOptions store_options;
        store_options.read_only = true;
        ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(options->archive, store_options));
        ASBUILT_ASSIGN_OR_RETURN(auto scans, ReadScans(*store));
        ASBUILT_ASSIGN_OR_RETURN(ScanInfo scan, FindScan(scans, options->scan));
        ProgressReporter progress("export", 0, "tiles", invocation.common.progress);
        ASBUILT_ASSIGN_OR_RETURN(std::uint64_t points,
                                 ExportPoints(*store, scan, exported, &progress));
        progress.Finish();
        if (!invocation.common.quiet && options->output != "-")
          std::printf("%s: %llu points of scan %u %s\n", options->output.c_str(),
                      static_cast<unsigned long long>(points), scan.id, scan.name.c_str());
        return Status::Ok();
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name")->required();
  command->add_option("--layer", options->layer, "Layer to export: points, smoothed, normals")
      ->capture_default_str();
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
