// Automatic detection of base surfaces over a whole scan (seed 000 §4.3 run without a user, the
// `detect` half of issue 11): region growing from automatically chosen seeds, the regions merged
// into primitives.
//
// Owns: seeding, growth over the scan lattice (algorithms/surface_tiles.hpp), the choice of the
// surface type, the merge of regions that describe one surface, and the per-point label map.
//   1. Plane pass, tile by tile: seeds are the points with the highest planarity confidence k_p
//      (seed 001 eq. 4.2, from the `normals` layer) whose 7 × 7 window is unlabelled and fits a
//      plane within the seed tolerance. A plane grows over the lattice 8-neighbourhood while a
//      point lies within the distance tolerance of the current surface and its normal within the
//      angle tolerance of the surface's (the test of algorithms/region_growing.hpp), across an edge
//      no longer than the grid mesh's break length (max_edge_factor × the cell spacing at that
//      range: the mesh's depth-break rule, so growth does not jump a silhouette). A grown plane
//      that a cylinder fits markedly better is curved after all: it is undone and left to pass 2.
//   2. Curved pass over what is left: seeds are 9 × 9 windows of unlabelled points that a cylinder
//      fits within the seed tolerance (a smooth, curvature-consistent patch; edges and clutter
//      fail). Cylinder, sphere, cone and torus are each grown to a trial size; the largest wins
//      (a more complex type only by a tenth more points), and is grown in full.
//   Growth refits whenever the region has grown by half, on a uniform sample of at most
//   `fit_sample` points; a refit whose robust scale jumps (a pipe into its elbow) rolls back to the
//   last good fit and stops. A region smaller than `min_points` is undone, and its seed window
//   is not tried again.
//   3. Merge: regions of the same type with compatible parameters (planes within 2° and 2 × the
//      distance tolerance; cylinders by axis, axis line and radius; spheres by centre and radius;
//      cones and tori likewise) whose bounding boxes are at most max(`merge_gap`, half the
//      smaller piece's box diagonal) apart are one primitive
//      with several pieces (a wall cut by a column's shadow, the paper's Fig. 9), refitted on
//      their joint sample.
// Memory: the tile cache budget, plus 8 bytes per point of the scan for the label and visit maps
// (DetectScan refuses a scan for which they exceed the budget it is given), plus per region its
// member list (8 bytes a point, at most max_region_points) and its fit sample.
// Thread-safety: one call per SurfaceTiles at a time; the result is a value.
#pragma once

#include <cstdint>
#include <vector>

#include "algorithms/primitive_fit.hpp"
#include "algorithms/surface_tiles.hpp"
#include "engine/progress.hpp"

namespace asbuilt {

struct DetectOptions {
  double distance_tolerance = 0.004;  // metres, at least; 3 × the seed's robust scale when larger
  double angle_tolerance_degrees = 15;
  double max_seed_scale = 0.003;      // a seed window's robust residual scale, metres
  double min_plane_confidence = 0.9;  // k_p of a plane seed point
  std::uint64_t min_points = 400;     // smallest region kept
  std::uint64_t max_region_points = 20'000'000;
  std::uint64_t trial_points = 3000;  // curved types compete on regions up to this size
  std::uint32_t seed_stride = 4;      // seed candidates on every stride-th cell of a tile
  double max_edge_factor = 20;        // the grid mesh's depth-break rule (algorithms/grid_mesh.hpp)
  std::size_t fit_sample = 20'000;    // points a refit uses at most
  double merge_gap = 0.3;             // metres between bounding boxes of pieces merged
  bool curved = true;                 // run pass 2
};

// One grown region of one surface.
struct DetectedPiece {
  std::uint64_t points = 0;
  Vec3 box_min{}, box_max{};         // scanner frame
  std::vector<std::uint32_t> tiles;  // row-major indices of the tiles holding its points
};

struct DetectedPrimitive {
  std::uint32_t id = 0;  // 1.., the value of its points in the label map
  FitResult fit;         // on the joint sample of its pieces; `inliers` counts that sample
  std::uint64_t points = 0;
  double distance_tolerance = 0;
  Vec3 box_min{}, box_max{};
  // Cylinders and cones: the extent of the points along the axis from axis_point, metres.
  double axial_min = 0, axial_max = 0;
  std::vector<DetectedPiece> pieces;
};

// The label of every point: primitive id, 0 for none; labels[tile index][point].
struct DetectLabels {
  std::vector<std::vector<std::uint32_t>> tiles;
};

struct DetectStats {
  std::uint64_t plane_seeds = 0, curved_seeds = 0;  // seed windows tried
  std::uint64_t regions = 0;                        // regions kept before the merge
  std::uint64_t undone_planes = 0;                  // grown as planes, found curved
  std::uint64_t points_labelled = 0, points = 0;
  std::uint64_t tiles_decoded = 0;
};

struct DetectResult {
  std::vector<DetectedPrimitive> primitives;  // by id, largest first
  DetectLabels labels;
  DetectStats stats;
};

// Detects the primitives of `tiles`' scan. `label_budget_bytes` bounds the label and visit maps
// (kInvalidArgument naming the budget needed when the scan needs more). `progress`, if given,
// advances by tiles, twice per tile (one per pass). Errors of the tiles otherwise.
Result<DetectResult> DetectPrimitives(SurfaceTiles& tiles, const DetectOptions& options,
                                      std::uint64_t label_budget_bytes,
                                      ProgressReporter* progress = nullptr);

}  // namespace asbuilt
