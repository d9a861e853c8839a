// `asbuilt tiles ARCHIVE --scan ID -o DIR/`: the reflectance image as a z/x/y web-map pyramid;
// `--overview [--kinds K,...]`: its coarse zooms stored in the archive (stored_overview.hpp).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <sstream>

#include "engine/imaging/image_pyramid.hpp"
#include "engine/imaging/stored_overview.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"
#include "tools/cli/overview_write.hpp"

namespace asbuilt::cli {
namespace {

struct TilesCliOptions {
  std::string archive, scan, output, percentile, sampling = "nearest";
  int max_zoom = -1;
  std::uint32_t stretch_tiles = 0;
  bool overview = false;
  std::string kinds = "reflectance";
};

// --overview: the overviews of the kinds asked, written into the archive.
Status StoreOverviews(const TilesCliOptions& options, const Invocation& invocation) {
  std::vector<ImageKind> kinds;
  std::istringstream list(options.kinds);
  for (std::string name; std::getline(list, name, ',');) {
    ASBUILT_ASSIGN_OR_RETURN(const ImageKind kind, ParseImageKind(name));
    kinds.push_back(kind);
  }
  std::uint32_t id = 0;
  std::string store;  // the archive, or the shard of an unmerged --cluster job holding the scan
  {
    ASBUILT_ASSIGN_OR_RETURN(const FederatedScan opened,
                             OpenFederatedScan(options.archive, options.scan));
    id = opened.scan().id;
    store = opened.located.index == 0 ? options.archive : opened.store().directory();
  }
  return WriteScanOverviews(store, {id}, kinds, invocation.common.EffectiveThreads(),
                            invocation.common.memory_bytes, invocation.common.quiet);
}

}  // namespace

void AddTilesCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<TilesCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "tiles",
      "Write a scan's reflectance image as a z/x/y PNG tile pyramid (web-map convention, 256 px)",
      [options, &invocation]() -> Status {
        if (options->output.empty() && !options->overview)
          return Status::InvalidArgument("tiles: give -o DIR, --overview or both");
        if (options->overview) ASBUILT_RETURN_IF_ERROR(StoreOverviews(*options, invocation));
        if (options->output.empty()) return Status::Ok();
        PyramidOptions pyramid;
        pyramid.directory = options->output;
        pyramid.max_zoom = options->max_zoom;
        ASBUILT_ASSIGN_OR_RETURN(pyramid.sampling, ParseSampling(options->sampling));
        if (!options->percentile.empty()) {
          ASBUILT_ASSIGN_OR_RETURN(pyramid.percentiles, ParsePercentiles(options->percentile));
        }
        pyramid.stretch_tiles = options->stretch_tiles;
        pyramid.memory_bytes = invocation.common.memory_bytes;
        pyramid.threads = invocation.common.EffectiveThreads();
        // The store holding the scan: the archive's, or a shard of an unmerged --cluster job.
        ASBUILT_ASSIGN_OR_RETURN(const FederatedScan opened,
                                 OpenFederatedScan(options->archive, options->scan));
        const TileStore* store = &opened.store();
        const ScanInfo& scan = opened.scan();
        ASBUILT_ASSIGN_OR_RETURN(const PyramidPlan plan, PlanImagePyramid(scan, pyramid));
        if (!invocation.common.quiet) {
          // Said before the work: a deep zoom over a wide scan is millions of tiles.
          const PyramidLevel& deepest = plan.levels.back();
          std::fprintf(stderr,
                       "tiles: zoom 0..%d over the scan's extent: at most %llu tiles (zoom %d: %u "
                       "x %u), %llu MiB of bands\n",
                       plan.max_zoom, static_cast<unsigned long long>(plan.tiles()), plan.max_zoom,
                       deepest.columns, deepest.rows,
                       static_cast<unsigned long long>(plan.band_bytes >> 20));
        }
        ProgressReporter progress("tiles", 0, "rows", invocation.common.progress, stderr, "pixels");
        ASBUILT_ASSIGN_OR_RETURN(const PyramidSummary summary,
                                 WriteImagePyramid(*store, scan, pyramid, plan, &progress));
        progress.Finish();
        if (!invocation.common.quiet)
          std::printf("%s: %llu tiles, zoom 0..%d, of scan %u %s\n", options->output.c_str(),
                      static_cast<unsigned long long>(summary.tiles_written), summary.max_zoom,
                      scan.id, scan.name.c_str());
        return Status::Ok();
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name")->required();
  command
      ->add_option("--max-zoom", options->max_zoom,
                   "Deepest zoom (default: pixels no wider than the scan's columns)")
      ->check(CLI::Range(-1, 16));
  command->add_option("--percentile", options->percentile,
                      "LO,HI: stretch between these percentiles instead of min..max");
  command->add_option(
      "--stretch-tiles", options->stretch_tiles,
      "Estimate the percentiles from at most N tiles spread over the scan instead of every tile "
      "(0: every tile; the browser studio's tiles and views use 256)");
  command->add_option("--sampling", options->sampling, "nearest or bilinear")
      ->capture_default_str();
  command->add_option("-o,--output", options->output, "Output directory");
  command->add_flag("--overview", options->overview,
                    "Store the scan's overview in the archive: zooms 0.." +
                        std::to_string(kOverviewMaxZoom) +
                        " of the pyramid as the browser studio serves them (its stretch of " +
                        std::to_string(kOverviewStretchTiles) +
                        " tiles), read instead of rendered while the layer shown is unchanged "
                        "(ingest stores reflectance's)");
  command
      ->add_option("--kinds", options->kinds,
                   "With --overview: the image kinds, comma separated (reflectance, range, "
                   "colour, normals, confidence, labels, distance, regions)")
      ->capture_default_str();
}

}  // namespace asbuilt::cli
