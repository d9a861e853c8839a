// The regions of a segmented sector as patches: the interface between segmentation (stage 5,
// discrete_contour.hpp) and closing (stage 6, §4.6): per region an open TriangleMesh G_i in the
// world frame and which side of the model it lies on, with the figures `asbuilt segment` prints.
//
// Owns: ExtractRegionMesh — per region id the sector's triangles with all three corners in that
// region, vertices renumbered — and the per-region report (vertices, area, mean and peak K, side:
// material removed where the mean K < 0, the patch inside the model; added where it is > 0).
// Memory: the patches (a copy of the regions' part of the sector).
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <string_view>
#include <vector>

#include "algorithms/update/region_side.hpp"
#include "algorithms/update/sector_mesh.hpp"

namespace asbuilt {

struct RegionPatch {
  std::uint32_t id = 0;
  std::uint32_t scan = 0;  // the scan whose mesh it lies in (scans are not stitched: one each)
  TriangleMesh mesh;       // open patch G_i, world frame, the sector's winding
  RegionSide side = RegionSide::kRemoved;
  std::uint64_t vertices = 0;  // the region's vertices (some may be in no triangle of it)
  double area = 0;             // m², the patch's triangles
  double mean_k = 0;           // m, over the region's vertices
  double peak_k = 0;           // m, the K of largest |K|
};

// One patch per region id > 0 present in `region` (per sector vertex, 0 = none), in id order.
// kInvalidArgument when `region` is not one id per vertex; kBadInput naming the region when a
// region spans no triangle, or when no vertex carries a region.
Result<std::vector<RegionPatch>> ExtractRegionMesh(const SectorMesh& sector,
                                                   const std::vector<std::uint32_t>& region);

}  // namespace asbuilt
