// Region growing of a base surface from a seed (seed 000 §4.3, Fig. 9: the user selects a seed
// region; the system loads just the tiles it needs, fits a surface to the seed and grows it while
// the points lie on the surface; §5.2: cylinders snapped to standard pipe sizes): the library
// entry point of seeded fits, for `asbuilt fit` and the fit job (algorithms/jobs/fit_job.hpp).
//
// Owns: the choice of where a region grows, and the report of a seeded fit.
//   - FitSurfaceFromSeed picks the neighbourhood: the scan lattice with the stored normals
//     (algorithms/growth/lattice_neighbourhood.hpp, as automatic detection grows) wherever the
//     scan is a lattice and every one of its point tiles has its `normals` tile; the grid mesh with
//     one-ring normals (algorithms/growth/mesh_neighbourhood.hpp) otherwise — binned clouds
//     meshed by Delaunay, archives without normals. `over` forces one; the result says which.
//   - The growth is one algorithm over either (algorithms/growth/seeded_growth.hpp and
//     surface_grower.hpp): the same acceptance, refits, drift rule, final fit, snap and `auto`
//     type selection.
// Why the lattice first: on the 1.01 M-point pipe of bench/detect_pipe.json the lattice grows the
// whole pipe in about 0.2 s, the mesh 828 k of its points in 3.2 s (its one-ring normals are
// noisy at close range: at 15° it stops after 1.9 k).
// GrowRegion is the same growth over a MeshView the caller holds (the seed-only fits of
// tests/tools/pipe_fit_test.cpp, callers still written against the mesh).
// Memory: the tile cache (`cache_bytes`), the region (8 bytes a point; the mesh's look-up maps
// about 100 bytes a vertex) and its fit sample (at most 20 000 points); max_vertices bounds it.
// Thread-safety: reentrant; FitSurfaceFromSeed reads the store through snapshots of its own.
// GrowRegion: one call at a time per MeshView.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "algorithms/growth/growth_observer.hpp"
#include "algorithms/primitive_fit.hpp"
#include "algorithms/snap_fit.hpp"
#include "engine/mesh/mesh_view.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// Where a region grows.
enum class GrowOver { kAuto, kLattice, kMesh };
std::string_view GrowOverName(GrowOver over);  // "auto", "lattice", "mesh"
Result<GrowOver> ParseGrowOver(std::string_view name);

struct SurfaceFitOptions {
  std::optional<PrimitiveType> type;  // none: auto
  GrowOver over = GrowOver::kAuto;
  // Metres, at least: 3 × the seed fit's robust scale when larger. None: 4 mm.
  std::optional<double> distance_tolerance;
  double angle_tolerance_degrees = 20;  // as `asbuilt fit` (detection grows at 15)
  std::uint64_t max_vertices = 5'000'000;
  bool grow = true;                          // false: fit the seed only
  std::optional<SnapOptions> snap;           // cylinders: snap to a standard size
  std::uint64_t cache_bytes = 256ull << 20;  // decoded tiles (FitSurfaceFromSeed)
  // Told as the region grows (algorithms/growth/growth_observer.hpp); may stop the fit.
  const GrowthObserver* observer = nullptr;
};

struct SurfaceFit {
  GrowOver over = GrowOver::kLattice;  // the neighbourhood it grew over: lattice or mesh
  FitResult seed_fit;                  // on the seed's usable points
  FitResult fit;                       // on the grown region
  std::optional<SnappedFit> snapped;
  std::vector<VertexHandle> vertices;  // the region, in the order grown
  int refits = 0;
  bool drifted = false;  // growth stopped where a refit's residual scale jumped
  double distance_tolerance = 0;
  std::vector<TileCoord> tiles;  // every tile decoded for the region
  // Cylinders and cones: where the region's points end along the final surface's axis (from its
  // axis_point along axis_dir, metres; seeded_growth.hpp), what `model from-fit` cuts a pipe at.
  std::optional<std::array<double, 2>> axial_extent;
};

// The names the callers of the mesh growth know these by.
using GrowOptions = SurfaceFitOptions;
using GrowResult = SurfaceFit;

// Fits a base surface to the points in `seed` cells of `scan` and grows it (see the header).
// kInvalidArgument when the seed is outside the grid, holds too few usable points for the type,
// or no type fits it; kNotFound when the scan has neither the `normals` layer nor the `mesh`
// layer to grow over (or lacks the one `over` names); errors of the store otherwise.
Result<SurfaceFit> FitSurfaceFromSeed(const TileStore& store, const ScanInfo& scan,
                                      std::span<const CellCoord> seed,
                                      const SurfaceFitOptions& options);

// The same growth over `view`'s mesh (`over` and `cache_bytes` are not used). Errors as above.
Result<SurfaceFit> GrowRegion(MeshView& view, std::span<const CellCoord> seed,
                              const SurfaceFitOptions& options);

}  // namespace asbuilt
