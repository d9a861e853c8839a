// Detection's region passes over one strip of a scan (algorithms/detect.hpp, steps 1 and 2):
// seeding, the choice of the surface type and growth over the lattice, confined to a range of
// tile columns, giving the strip's kept regions (pieces) and the label of each of its points.
// Seeds lie in the strip's own columns (those within the halo's width of a border last); growth
// reaches on into a halo of its neighbours' columns and stops at the halo's end like at a depth
// break. Strips are independent — each has its own label maps and reads its own tiles — so that
// detection runs them in parallel and merges their pieces (algorithms/detect_merge.hpp), where
// two strips' labels of one halo tile are deduplicated.
// Memory: the label and visit maps within `maps_budget` (algorithms/growth/point_maps.hpp), the
// pieces (a merge sample of at most 24 KB each) and the strip's packed labels.
// Thread-safety: one call per SurfaceTiles at a time; calls on different SurfaceTiles over one
// store may run in parallel.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <vector>

#include "algorithms/detect.hpp"
#include "algorithms/growth/lattice_neighbourhood.hpp"
#include "algorithms/surface_tiles.hpp"
#include "engine/run/progress.hpp"

namespace asbuilt {

// A kept region: what the merge and the report need of it.
struct RegionPiece {
  PrimitiveType type = PrimitiveType::kPlane;
  std::uint32_t label = 0;  // in its strip's label space
  FitResult fit;
  double tolerance = 0;
  // A sample for the merge (the joint refit, whether it lies on another piece): at most
  // kPieceSample points, evenly over the region's fit sample, in single precision (scanner frame,
  // where a float is within a few µm), so a piece costs 24 KB at most whatever its size.
  static constexpr std::size_t kPieceSample = 1024;
  std::vector<std::array<float, 3>> points, normals;
  Vec3 centroid{};
  DetectedPiece info;
  Vec3 axial_lo{}, axial_hi{};  // cylinders and cones: the extreme points of the axis in use
};

// Seeds in tile columns [first_col, end_col) of the grid (the strip's own); growth in the columns
// `grow` allows: the strip and a halo of its neighbours' columns (the whole grid, the azimuth wrap
// included, when it spans every column), so that a region cut by the strip's border still sees
// its surface beyond it.
struct StripRange {
  std::uint32_t first_col = 0, end_col = 0;
  LatticeRules grow;
};

struct StripResult {
  std::vector<RegionPiece> pieces;
  // The labels (piece labels) of every tile growth may reach (the strip's and its halo's), the
  // rest empty: in the halo, another strip's tiles, which the merge deduplicates.
  DetectLabels labels;
  std::uint32_t labels_end = 1;  // every label used is below this
  DetectStats stats;             // seeds, regions, undone, edge-on, labelled, maps
};

// The passes over `strip`. Errors as DetectPrimitives (cancel, the maps outgrowing their
// budget, the tiles').
Result<StripResult> DetectStrip(SurfaceTiles& tiles, const DetectOptions& options, StripRange strip,
                                std::uint64_t maps_budget, ProgressReporter* progress,
                                const std::atomic<bool>* cancel);

}  // namespace asbuilt
