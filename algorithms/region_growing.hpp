// Region growing of a base surface over the grid mesh, seed 000 §4.3 (Fig. 9): the user selects
// a seed region; the engine loads just the tiles it needs, fits a surface to the seed and grows
// it over the mesh adjacency while the vertices lie on the surface.
//
// Owns: seed → fit → breadth-first growth through MeshView neighbours → refits → final fit.
//   - Normals: each vertex's normal is the PCA normal of its mesh one-ring (algorithms/normals.hpp
//     EstimateNormal), facing the scanner; it is needed for the cylinder, cone and torus
//     initialisation and for the angle test.
//   - Acceptance of a neighbour: |distance to the current surface| ≤ distance tolerance (default
//     max(3 mm, 3 × the robust scale of the seed fit)) and the angle between its normal and the
//     surface normal at its foot ≤ angle tolerance (default 20°). A fixture, a flange or an
//     occluding object breaks one or the other, so the region stops there; pieces behind it stay
//     separate regions of the same surface type (the paper's Fig. 9).
//   - Refit whenever the region has grown by half since the last fit. When a refit's robust
//     residual scale exceeds 1.5 × the seed's (at least 0.5 mm), the region has run onto a
//     tangent-continuous neighbour (a pipe into its elbow): it falls back to its size at the last
//     good fit and stops (`drifted`). A last fit on the whole region, and for cylinders the
//     standard-size snap (algorithms/snap_fit.hpp) when asked.
//   - `auto`: plane, cylinder, sphere and cone are each fitted to the seed and grown to a trial
//     size (20 000 vertices); the largest region wins, a more complex type (plane < cylinder <
//     sphere < cone) only when its region is a tenth larger, and is grown in full. A cylinder,
//     sphere or cone whose radius exceeds 20 × the seed's extent is a plane in disguise and not a
//     candidate. Without growth, the simplest type whose seed RMS is
//     within 20 % of the best.
// Tiles are decoded on demand through the view, so a region touches only the tiles it grows into
// (and their first ring, where the one-ring of a border vertex lies); TouchedTiles says which.
// Memory: the view's cache plus about 80 bytes per region vertex.
// Thread-safety: one call at a time per MeshView.
#pragma once

#include <optional>
#include <span>
#include <vector>

#include "algorithms/primitive_fit.hpp"
#include "algorithms/snap_fit.hpp"
#include "engine/mesh_view.hpp"

namespace asbuilt {

struct GrowOptions {
  std::optional<PrimitiveType> type;         // none: auto
  std::optional<double> distance_tolerance;  // metres; default from the seed fit
  double angle_tolerance_degrees = 20;
  std::uint64_t max_vertices = 5'000'000;
  bool grow = true;                 // false: fit the seed only
  std::optional<SnapOptions> snap;  // cylinders: snap to a standard size
};

struct GrowResult {
  FitResult seed_fit;  // on the seed's vertices
  FitResult fit;       // on the grown region
  std::optional<SnappedFit> snapped;
  std::vector<VertexHandle> vertices;  // the region, in the order grown
  int refits = 0;
  bool drifted = false;  // growth stopped where a refit's residual scale jumped (see above)
  double distance_tolerance = 0;
  std::vector<TileCoord> tiles;  // every tile decoded for the region
};

// Grows from the vertices in `seed` cells (no-return cells are skipped). kInvalidArgument when
// the seed holds too few vertices for the type, or fitting fails; errors of the view otherwise.
Result<GrowResult> GrowRegion(MeshView& view, std::span<const CellCoord> seed,
                              const GrowOptions& options);

}  // namespace asbuilt
