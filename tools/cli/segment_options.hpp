// The sector and seed options that `asbuilt segment` and `asbuilt update-solid` share (seed 001
// §4.5): the sector's cells or world box, the seeds (pixels, boxes of cells, a threshold), the
// method and the contour's band — declared once, parsed into algorithms/update's SectorMeshOptions
// and SegmentRequest.
// Thread-safety: plain functions.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "algorithms/update/sector_mesh.hpp"
#include "algorithms/update/segment_request.hpp"

namespace asbuilt::cli {

struct SegmentOptions {
  std::string method = "contour", rect, bbox;
  std::vector<std::string> seed_pixels, boxes;
  std::optional<double> threshold;
  double band = 0.1;
  std::uint32_t min_vertices = 20, max_iterations = 1000;
};

void AddSegmentOptions(CLI::App* command, SegmentOptions& o);

// --rect (cells of each scan, checked against `first`'s grid) and --bbox (world, metres).
Result<SectorMeshOptions> SectorOptions(const SegmentOptions& o, const ScanInfo& first);

// The request: seeds in `first`'s grid, the baseline's cut (--threshold, else where f_ex = 0.5),
// the contour's band and iterations. kInvalidArgument for a bad method, band or cell text.
Result<SegmentRequest> MakeSegmentRequest(const SegmentOptions& o, const ScanInfo& first);

}  // namespace asbuilt::cli
