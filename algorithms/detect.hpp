// Automatic detection of base surfaces over a whole scan (seed 000 §4.3 run without a user, the
// `detect` half of issue 11): region growing from automatically chosen seeds, the regions merged
// into primitives.
//
// Owns: seeding, the choice of the surface type, the merge of regions that describe one surface,
// and the per-point label map; growth itself is algorithms/lattice_growth.hpp (the 8-neighbourhood
// of the lattice, the stored normals, the grid mesh's depth-break rule on each edge, warm-started
// refits on a bounded sample, roll-back on drift).
//   0. Strips: the scan is cut into strips of whole tile columns, about strip_points points each
//      (from the scan's size only), and steps 1 and 2 run per strip (algorithms/detect_strip.hpp),
//      in parallel on TBB. A strip seeds in its own columns (those within strip_halo columns of a
//      border last) and grows on into strip_halo tile columns of its neighbours, stopping there;
//      step 3 merges over all strips and deduplicates the labels of the halo tiles
//      (algorithms/detect_merge.hpp), so a surface across a border is one primitive. A scan under
//      2 × strip_points is one strip, grown as before strips.
//   1. Plane pass, tile by tile: seeds are points on every seed_stride-th cell, highest planarity
//      confidence k_p first (seed 001 eq. 4.2, from the `normals` layer), whose free 7 × 7 (else
//      5 × 5) window fits a plane within max_seed_scale. A grown plane that a quadratic height
//      field fits markedly better (RMS under 0.7 ×) is a strip of a large cylinder (a column): it
//      is undone and its points are left to pass 2.
//   2. Curved pass over what is left: seeds are free 9 × 9 (else 5 × 5) windows that a quadric
//      fits within max_seed_scale (smooth, curvature-consistent patches; edges, corners and
//      clutter fail); a seed falling back to 5 × 5 marks only those cells tried (a pipe 7 cells
//      wide holds no 9 × 9 window, and the next seeds along it lie in this one's). Cylinder, sphere, cone and torus are each grown to trial_points; the
//      largest wins (a more complex type by a tenth more points, or on as many at a residual
//      scale under 0.8 ×) and is grown in full; then the more complex types are fitted to the
//      grown region, where they are well conditioned, and one that fits markedly better and grows
//      as large replaces it (a cylinder along a capital's generator becomes its cone). A cone
//      whose radius changes by less than the tolerance over its length becomes a cylinder.
//   A region under min_points, or a curved one that is a plane in disguise (radius over ten times
//   its size, or over its size with no curvature a quadric sees), is undone, and its points seed
//   nothing more in that pass.
//   3. Merge: regions of one type with compatible parameters (planes within 2° and 2 × the
//      distance tolerance; cylinders by axis, axis line and radius; spheres by centre and radius;
//      cones and tori likewise) whose bounding boxes are at most max(merge_gap, half the smaller
//      region's box diagonal) apart are one primitive with several pieces (a wall seen between
//      pilasters, the paper's Fig. 9), refitted on their joint sample from the largest piece's
//      surface; a region nine tenths on a larger neighbour of another type joins it; pieces of two
//      strips that label the same points of a halo tile are one surface, and such a point keeps
//      its own strip's label.
// Memory: the tile cache budget, plus the label and visit maps within the budget given (8 bytes
// a point of the tiles in use, the others packed, algorithms/growth/point_maps.hpp), plus the
// packed labels of the result, plus per region its member list (8 bytes a point, at most its
// strip's and halo's points) and its fit sample (bounded), plus per kept piece a merge sample of
// 24 KB at most. The archive's mapped pages leave the resident set as the tiles are read
// (algorithms/surface_tiles.hpp).
// Worst case: each tile is read by both passes plus the growth that reaches it; a seed costs a
// few small fits, a region O(points) growth plus O(log points) refits on a bounded sample.
// Thread-safety: one call per SurfaceTiles at a time; the store overload runs its strips on
// threads of its own, each with its SurfaceTiles; the result is a value.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "algorithms/primitive_fit.hpp"
#include "algorithms/snap_fit.hpp"
#include "algorithms/surface_tiles.hpp"
#include "engine/run/progress.hpp"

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
  // Strips of about this many points (whole tile columns) are grown independently, in parallel,
  // and their pieces merged (the first two steps per strip, the merge over all); the strips
  // follow from the scan's size alone, so the result does not depend on the threads. Each strip
  // seeds in its own columns, those within strip_halo columns of a border last, and grows on
  // into strip_halo tile columns of its neighbours, where the merge deduplicates the two strips'
  // labels (algorithms/detect_merge.hpp): a surface cut by a border is grown past it from either
  // side and its pieces share points there, so it is not left as short pieces of other types.
  // Why 4 M: an ordinary scan of 8 M points or more runs on two cores, and a region's member list
  // is bounded by its strip; why a halo of one tile column: two were no better (the hall at
  // 9.3 M points: 25 false of 252 against 22 of 248, algorithms/README.md).
  std::uint64_t strip_points = 4'000'000;
  std::uint32_t strip_halo = 1;
  // Cylinders snapped to a standard pipe size (seed 000 §5.2, algorithms/snap_fit.hpp): refitted
  // on the primitive's joint sample with the radius fixed to the nearest size within tolerance.
  std::optional<SnapOptions> snap;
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
  // With DetectOptions::snap, a cylinder's snap: `fit` is then the snapped fit when a size was
  // taken (snapped->free the fit with the radius free), else the free fit.
  std::optional<SnappedFit> snapped;
  std::string snap_error;  // why the snap's fits failed (the free fit then stands), else empty
  std::uint64_t points = 0;
  double distance_tolerance = 0;
  Vec3 box_min{}, box_max{};
  // Cylinders and cones: the extent of the points along the axis from axis_point, metres.
  double axial_min = 0, axial_max = 0;
  std::vector<DetectedPiece> pieces;
};

// The label of every point: primitive id, 0 for none, per tile in the point order of its
// PointTile. Each tile is held packed (the store's Zstd blob frame, storage/blob_codec.hpp: a tile
// of a few primitives packs to a few hundred bytes), so a scan's labels do not cost 4 bytes a
// point while they wait to be written.
class DetectLabels {
 public:
  DetectLabels() = default;
  explicit DetectLabels(std::uint32_t tiles) : packed_(tiles), sizes_(tiles, 0) {}
  std::uint32_t tile_count() const { return static_cast<std::uint32_t>(sizes_.size()); }
  // Tile t's labels (empty for a tile without points). kInternal if its bytes do not unpack.
  // REQUIRES (Tile, Set): t < tile_count().
  Result<std::vector<std::uint32_t>> Tile(std::uint32_t t) const;
  // Replaces tile t's labels.
  void Set(std::uint32_t t, std::span<const std::uint32_t> labels);
  std::uint64_t packed_bytes() const { return packed_bytes_; }

 private:
  std::vector<std::vector<std::uint8_t>> packed_;
  std::vector<std::uint32_t> sizes_;
  std::uint64_t packed_bytes_ = 0;
};

struct DetectStats {
  std::uint64_t plane_seeds = 0, curved_seeds = 0;  // seed windows tried
  std::uint64_t regions = 0;                        // regions kept before the merge
  std::uint64_t undone_planes = 0;                  // grown as planes, found curved
  std::uint64_t edge_on = 0;  // rejected: a plane through the scanner, or points along its rays
  std::uint64_t points_labelled = 0, points = 0;
  std::uint64_t tiles_decoded = 0;
  // The label and visit maps (algorithms/growth/point_maps.hpp): their peak bytes (resident and
  // packed) and how many times a tile was packed to stay within the budget.
  std::uint64_t maps_peak_bytes = 0, maps_packs = 0;
};

struct DetectResult {
  std::vector<DetectedPrimitive> primitives;  // by id, largest first
  DetectLabels labels;
  DetectStats stats;
};

struct DetectMemory {
  std::uint64_t cache_bytes = 512ull << 20;  // decoded tiles, shared out among the strips running
  std::uint64_t maps_bytes = 256ull << 20;   // label and visit maps, likewise
};

// Detects the primitives of `tiles`' scan, its strips one after the other. `label_budget_bytes`
// bounds the label and visit maps: past it the tiles used least recently are packed (results do not
// depend on the budget); kInvalidArgument naming the budget needed when it cannot hold the maps of
// a tile and its eight neighbours (8 bytes a point of a full tile), or, found while detecting, when
// the packed maps with the working tiles' outgrow it. `progress`, if given, advances by one per
// tile and pass (twice per tile with the curved pass). kCancelled once `cancel` is raised (checked
// before each tile of each pass). Errors of the tiles otherwise.
Result<DetectResult> DetectPrimitives(SurfaceTiles& tiles, const DetectOptions& options,
                                      std::uint64_t label_budget_bytes,
                                      ProgressReporter* progress = nullptr,
                                      const std::atomic<bool>* cancel = nullptr);

// As above, the strips on up to `threads` TBB threads, each reading `scan` through a SurfaceTiles
// of its own; the same result whatever `threads`. Each strip running at once has its share of
// `memory` (the budget check is on the maps' share).
Result<DetectResult> DetectPrimitives(const TileStore& store, const ScanInfo& scan,
                                      const DetectOptions& options, const DetectMemory& memory,
                                      int threads, ProgressReporter* progress = nullptr,
                                      const std::atomic<bool>* cancel = nullptr);

}  // namespace asbuilt
