#include "algorithms/update/segment_request.hpp"

#include <cmath>

namespace asbuilt {

double DefaultThreshold(const ContourParams& params) {
  return std::pow(0.14 / 0.86, 1 / params.alpha) * params.band;
}

Result<Segmentation> SegmentSector(const SectorMesh& sector, const SegmentRequest& request) {
  if (request.method == SegmentMethod::kThreshold)
    return SegmentByThreshold(sector, request.threshold, request.min_vertices);
  std::vector<std::vector<std::uint32_t>> seeds;
  std::uint64_t dropped = 0;  // threshold components under min_vertices: counted, not seeded
  for (std::size_t i = 0; i < request.seed_cells.size(); ++i) {
    seeds.push_back(VerticesInCells(sector, request.seed_scan, request.seed_cells[i]));
    if (seeds.back().empty()) {
      const std::string name =
          i < request.seed_names.size() ? request.seed_names[i] : "seed " + std::to_string(i + 1);
      return Status::BadInput(name +
                              ": no mesh vertex of the sector in its cells (no return, or "
                              "outside the sector's cells or box)");
    }
  }
  if (request.seed_threshold) {
    auto components =
        ThresholdComponents(sector, *request.seed_threshold, request.min_vertices, &dropped);
    if (components.empty())
      return Status::BadInput("threshold " + std::to_string(*request.seed_threshold) +
                              " m: no set of " + std::to_string(request.min_vertices) +
                              " or more connected vertices has |K| above it (" +
                              std::to_string(dropped) + " smaller ones)");
    for (auto& c : components)
      seeds.push_back(std::move(c));
  }
  if (seeds.empty())
    return Status::InvalidArgument(
        "give a seed: a pixel, a box of cells or a threshold (or the threshold method)");
  ASBUILT_ASSIGN_OR_RETURN(
      Segmentation segmentation,
      SegmentByContour(sector, seeds, ResolveParams(sector.mesh, request.contour)));
  segmentation.dropped_components = dropped;
  return segmentation;
}

}  // namespace asbuilt
