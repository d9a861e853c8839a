// Plane extraction by Gauss-map clustering (seed 001 §4.3.1, after Chen & Chen [25]) on scans and
// meshes.
//
// Owns: the clustering. Points whose planarity confidence k_p (eq. 4.2) is under k_T are left
// out. A cluster starts at the free point of highest k_p and takes in a neighbour q of one of its
// points p while both criteria hold: n_c · n_q ≥ cos p_T (n_c the cluster's normal, taken again
// from the PCA of the cluster's points as it grows: every 5 % of growth, the mean of its point
// normals while it is under 16 points or not yet a patch) and max(|n_c · (p − q)|, |n_q · (p − q)|)
// ≤ cos o_T · |p − q| (o_T the angle p − q keeps from the normals: 80° means p − q lies within 10°
// of the plane). A cluster that ends under N_r points is discarded: its points seed and join no
// other (the seed's "discarded from the point cloud"). Clusters of one plane are then merged
// (plane_accumulator.hpp MergeCoplanar: normals within p_T, offsets within merge_distance or 3
// rms), so a wall seen in pieces is one plane.
//   Scans: over the scan lattice (algorithms/growth/lattice_neighbourhood.hpp: the 8 neighbours,
//   the grid mesh's depth-break rule, outliers left out) with the `normals` layer's normal and k_p
//   (algorithms/normals.hpp), seeded tile by tile (each tile's points by k_p, highest first), a
//   cluster growing on into whatever tiles it reaches. Memory: the tile cache and the label maps
//   within `memory_bytes` (maps past their share packed, algorithms/growth/point_maps.hpp), a
//   growing cluster's frontier and first N_r members, and per cluster its voxels.
//   Meshes: vertices with the PCA normal and k_p of their one-ring (two rings where the one holds
//   under 8 vertices; algorithms/normals.hpp EstimateNormal), turned to the side of the area-
//   weighted normals of their triangles; neighbours along the triangles' edges.
// Seed 001 §5.1's values: p_T 8°, o_T 80°, N_r 100 for scans and meshes of scans; p_T 3°, o_T 85°,
// N_r 200 for meshes of models (ForModels). The seed gives no k_T; 0.9 here, as detection's plane
// seeds (algorithms/detect.hpp).
// Thread-safety: each call is independent; one thread per call.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/registration/plane_accumulator.hpp"
#include "algorithms/registration/registration_types.hpp"
#include "engine/run/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct GaussMapOptions {
  double p_t_degrees = 8;        // p_T: the angle two normals of one plane may differ by
  double o_t_degrees = 80;       // o_T: the angle p − q keeps at least from the normals
  std::uint64_t n_r = 100;       // N_r: the smallest cluster kept
  double k_t = 0.9;              // k_T: points of lower planarity confidence are left out
  double merge_distance = 0.02;  // metres: how far clusters of one plane may be apart in offset
  double support_cell = 0.05;    // metres: the voxel side of each plane's support
  // Seed 001 §5.1's values for the mesh of a solid model.
  static GaussMapOptions ForModels() {
    GaussMapOptions o;
    o.p_t_degrees = 3;
    o.o_t_degrees = 85;
    o.n_r = 200;
    return o;
  }
};

// kInvalidArgument naming the parameter when one is out of range.
Status CheckGaussMapOptions(const GaussMapOptions& options);

struct GaussMapPlanes {
  std::vector<SupportedPlane> planes;  // most points first
  std::vector<PlaneSupport> supports;  // planes[i]'s support
  std::uint64_t points = 0;            // looked at (with a normal, not an outlier)
  std::uint64_t below_k_t = 0;         // of those, under k_T: left out
  std::uint64_t clusters = 0;          // grown to N_r or more, before merging
  std::uint64_t discarded_clusters = 0, discarded_points = 0;  // under N_r
  std::uint64_t merged = 0;      // clusters merged into a larger one of the same plane
  std::uint64_t tiles_read = 0;  // scans: tiles decoded (a tile read again after eviction counts)
};

// The planes of a scan (scanner frame), from its `normals` layer. kNotFound when the scan has no
// `normals` layer (run `asbuilt normals`); kCancelled when `cancel` is set; errors of the tiles.
// `progress` (may be null) advances by tiles seeded.
Result<GaussMapPlanes> FindScanPlanes(const TileStore& store, const ScanInfo& scan,
                                      const GaussMapOptions& options, std::uint64_t memory_bytes,
                                      ProgressReporter* progress = nullptr,
                                      const std::atomic<bool>* cancel = nullptr);

// The planes of a triangle mesh (its frame). kInvalidArgument for a triangle naming a vertex it
// does not have.
Result<GaussMapPlanes> FindMeshPlanes(std::span<const Vec3> vertices,
                                      std::span<const std::array<std::uint32_t, 3>> triangles,
                                      const GaussMapOptions& options);

}  // namespace asbuilt
