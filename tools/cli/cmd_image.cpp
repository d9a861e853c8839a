// `asbuilt image ARCHIVE --scan ID -o OUT.png`: a scan's equirect or Mercator image (seed 000 §3).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "engine/imaging/image_render.hpp"
#include "engine/imaging/png_writer.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"
#include "tools/cli/model_outlines.hpp"

namespace asbuilt::cli {
namespace {

struct ImageCliOptions {
  std::string archive, scan, kind = "reflectance", projection = "equirect", size, output;
  std::string percentile, sampling = "nearest";
  double max_latitude = 85;
  std::uint32_t stretch_tiles = 0;
  bool model = false;
};

}  // namespace

void AddImageCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<ImageCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "image",
      "Render a scan's reflectance, range, normals, confidence, colour, labels, distance or "
      "regions "
      "image "
      "(equirect or Mercator) as a PNG, streamed; as seen from the scanner (zenith up, azimuth "
      "increasing to "
      "the left)",
      [options, &invocation]() -> Status {
        ImageOptions image;
        ASBUILT_RETURN_IF_ERROR(CheckPngName(options->output));
        ASBUILT_ASSIGN_OR_RETURN(image.kind, ParseImageKind(options->kind));
        ASBUILT_ASSIGN_OR_RETURN(image.projection, ParseImageProjection(options->projection));
        ASBUILT_ASSIGN_OR_RETURN(image.sampling, ParseSampling(options->sampling));
        if (!options->size.empty()) {
          ASBUILT_ASSIGN_OR_RETURN(image.size, ParseImageSize(options->size));
        }
        if (!options->percentile.empty()) {
          ASBUILT_ASSIGN_OR_RETURN(image.percentiles, ParsePercentiles(options->percentile));
        }
        image.stretch_tiles = options->stretch_tiles;
        image.max_latitude_deg = options->max_latitude;
        image.output = options->output;
        image.memory_bytes = invocation.common.memory_bytes;
        image.threads = invocation.common.EffectiveThreads();
        // The store holding the scan: the archive's, or a shard of an unmerged --cluster job;
        // the model is the base's.
        ASBUILT_ASSIGN_OR_RETURN(const FederatedScan opened,
                                 OpenFederatedScan(options->archive, options->scan));
        const TileStore* store = &opened.store();
        const ScanInfo& scan = opened.scan();
        std::size_t features = 0;
        if (options->model) {
          ASBUILT_ASSIGN_OR_RETURN(image.overlay, ModelOutlines(opened.archive.base(), features));
        }
        ProgressReporter progress("image", 0, "rows", invocation.common.progress, stderr, "pixels");
        ASBUILT_ASSIGN_OR_RETURN(const ImageSummary summary,
                                 RenderImage(*store, scan, image, &progress));
        progress.Finish();
        if (!invocation.common.quiet)
          std::printf("%s: %u x %u %s %s image of scan %u %s\n", options->output.c_str(),
                      summary.size.width, summary.size.height, options->projection.c_str(),
                      options->kind.c_str(), scan.id, scan.name.c_str());
        if (options->model && !invocation.common.quiet)
          std::printf("  with the outlines of %zu model features (%llu pixels)\n", features,
                      static_cast<unsigned long long>(summary.overlay_pixels));
        return Status::Ok();
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--scan", options->scan, "Scan id or name")->required();
  command
      ->add_option("--kind", options->kind,
                   "reflectance (log intensity), range, normals or confidence (layer 'normals'), "
                   "colour (scans with RGB), labels (layer 'labels' of detect: one colour per "
                   "primitive, unlabelled points grey), distance (layer 'distance': blue inside "
                   "the model, white on it, red outside, over +-the 99th percentile of |K| or "
                   "--percentile's HI), regions (layer 'regions' of segment, drawn as labels)")
      ->capture_default_str();
  command->add_option("--projection", options->projection, "equirect or mercator")
      ->capture_default_str();
  command->add_option("--size", options->size,
                      "WxH pixels (default: a pixel per grid column, rows keeping the angular "
                      "aspect)");
  command->add_option("--percentile", options->percentile,
                      "LO,HI: stretch between these percentiles (default 1,99; 0,100 is min..max)");
  command->add_option(
      "--stretch-tiles", options->stretch_tiles,
      "Estimate the percentiles from at most N tiles spread over the scan instead of every tile "
      "(0: every tile; the browser studio's tiles and views use 256)");
  command->add_option("--sampling", options->sampling, "nearest or bilinear")
      ->capture_default_str();
  command->add_option("--max-latitude", options->max_latitude, "Mercator latitude clamp in degrees")
      ->capture_default_str();
  command->add_option("-o,--output", options->output, "Output PNG")->required();
  command->add_flag("--model", options->model,
                    "Draw the outlines of the archive's feature model over the image (red)");
}

}  // namespace asbuilt::cli
