// Segmentation of the sector mesh M_K* (seed 001 §4.5): the 3D discrete contour, and the
// threshold baseline it is measured against.
//
// Owns: (1) the discrete dynamic contour of Lobregt & Viergever (1995) carried onto a mesh with
// per-vertex K as seed 001 eqs 4.12–4.25 do — each contour point a mesh vertex, its local frame
// t̂/r̂ in the vertex's tangent plane, the internal force (curvature filtered by h), the external
// force 1 − 1/(1 + K^α) weighted by β, the total force T driving the velocity, moves along mesh
// edges only (τ, Δt = 1), resampling after every step — started from seed vertex sets (several
// regions at once, each its own contour), the result the vertices each final contour encloses;
// (2) the seeds: a vertex set grown by rings, or every connected component of |K| > threshold
// (one sign); (3) the baseline: those components themselves (|K| > threshold, connected over
// mesh edges, at least `min_vertices`).
// Where the seed leaves a choice, or does not work as printed (each said again at its place):
//   - forces are in units of the mean edge length ℓ (L&V's pixel): F_in = ℓ f_in r̂, β = −ℓ, so
//     eq 4.25 compares T's projection on e_μ with τ‖e_μ‖ as lengths, and μ is the move vector
//     closest in direction to T (the seed's "argmin_j(p_i·e_ij)" can only mean that);
//   - r̂ = n̂ × t̂ (eq 4.14 in the tangent plane): into the region for a contour running
//     counter-clockwise about n̂, the orientation the seed's β < 0 needs to expand;
//   - a pressure alone cannot stop a contour at K ≈ 0 (the seed's intent): the internal force
//     steps concave points on out over K = 0 vertices, so no outward step is taken onto a vertex
//     outside the pass band (f_ex < 0.5), and none onto another contour point (a fold);
//   - the stop rule: no point moved, or the contour repeats one of its last 8 states or has
//     reached no new vertex for 20 steps (points stepping out and back in place), or
//     max_iterations;
//   - the enclosed vertices: the triangles left of the final contour flooded up to it, less the
//     contour points outside the pass band (the ones it stopped on).
// Measured on the damaged monument (tests/algorithms/update/segment_monument_test.cpp): with
// these rules the seed's h and L&V's (−0.5, 1, −0.5) both reach IoU ≥ 0.95; without the hold
// the contour leaks a fringe of K ≈ 0 cells and cycles without end.
// Memory: the mesh's adjacency (about 40 bytes a vertex and 12 a triangle) and per region its
// contour and enclosed set.
// Thread-safety: pure functions of their inputs.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "algorithms/update/mesh_measures.hpp"
#include "algorithms/update/sector_mesh.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct ContourParams {
  double alpha = 3;  // eq 4.19's exponent (the seed's α = 3)
  // K scaling of eq 4.19: K_s = k_scale·|K|. 0 takes the seed's rule: the band of K that is
  // error, not change (its Fig 4.5b: 0–0.1 m), maps onto 0–0.86 of f_ex (the pass band of
  // Fig 4.7a): k_scale = (0.86/0.14)^(1/α) / band. f_ex = 0.5 at |K| = 0.546·band.
  double k_scale = 0;
  double band = 0.1;  // m, the seed's; a scan's noise and registration error decide it
  double beta = 0;    // eq 4.20; 0 takes the seed's −(mean edge length): the contour expands
  double tau = 0.5;   // eq 4.25
  double w_in = 1, w_ex = 1;                   // eq 4.21's weights (the seed's 1, 1)
  std::array<double, 3> filter{-0.5, 1, 0.5};  // eq 4.15's h = {h₋₁, h₀, h₁}, as the seed prints
  std::uint32_t max_iterations = 1000;
  // L&V's points lie a few pixels apart (their resampling keeps them between l_min and l_max);
  // ours are every vertex of an edge path (what tells the enclosed vertices), so eqs 4.12–4.15
  // take a point's neighbours `span` points away: the curvature of the contour, not of the
  // lattice's staircase.
  std::uint32_t span = 1;
  // A seed vertex set is grown by this many rings of neighbours before its border becomes the
  // initial contour: a contour of a few points has the curvature (≈ 2π/N per point) the internal
  // force turns against the expansion, so it must start a few edges wide.
  std::uint32_t seed_rings = 2;
  // No outward step onto a vertex outside the pass band (f_ex < 0.5): discrete_contour.cpp.
  bool hold_outside_pass_band = true;
};

// The external force's scalar f_ex (eq 4.19) of a distance K under `params` (k_scale resolved).
double ExternalForce(double k, const ContourParams& params);
// The mesh's resolution the contour measures its forces in (§4.5's β = −resolution): the mean of
// the triangles' edges, an interior edge once for each of its two triangles. Not MeanEdgeLength
// (each edge once): the contour was calibrated on this one, and the ~1 % between them changes
// which drop-outs it closes over (DiscreteContour.ClosesOverDropOutsTheThresholdLeaves).
double ContourResolution(const TriangleMesh& mesh);
// params with k_scale and beta resolved (beta from ContourResolution).
ContourParams ResolveParams(const TriangleMesh& mesh, ContourParams params);

struct SegmentedRegion {
  std::uint32_t id = 0;                 // 1, 2, ... (0 is "no region" in the per-vertex ids)
  std::vector<std::uint32_t> vertices;  // sector vertex indices, sorted
  std::uint32_t iterations = 0;         // contour steps taken (0 for the baseline)
  bool converged = false;  // no point moved, or it only moved in place (discrete_contour.cpp)
  std::uint32_t contour_points = 0;  // the final contour's points
};

struct Segmentation {
  std::vector<std::uint32_t> region;  // per sector vertex: its region id, 0 for none
  std::vector<SegmentedRegion> regions;
  std::uint64_t overlapping = 0;         // vertices two contours enclosed (given to the first)
  std::uint64_t dropped_components = 0;  // threshold components under min_vertices
};

// Connected components (over mesh edges) of the vertices with |K| > threshold, each of one sign
// of K, largest first; components under `min_vertices` are counted in `dropped`, not returned.
std::vector<std::vector<std::uint32_t>> ThresholdComponents(const SectorMesh& sector,
                                                            double threshold,
                                                            std::uint32_t min_vertices,
                                                            std::uint64_t* dropped);

// The baseline: ThresholdComponents as regions. kBadInput when no component is left.
Result<Segmentation> SegmentByThreshold(const SectorMesh& sector, double threshold,
                                        std::uint32_t min_vertices);

// The sector vertices of scan `scan` whose grid cells lie in `rect`.
std::vector<std::uint32_t> VerticesInCells(const SectorMesh& sector, std::uint32_t scan,
                                           const CellRect& rect);

// One contour per seed (a vertex set of the sector), all evolved to the stop rule. kBadInput
// naming the seed when it is empty, when its vertices' K is outside the pass band (f_ex < 0.5 on
// every one: a seed on K ≈ 0 has nothing to expand into), or when it spans no triangle.
Result<Segmentation> SegmentByContour(const SectorMesh& sector,
                                      const std::vector<std::vector<std::uint32_t>>& seeds,
                                      const ContourParams& params);

}  // namespace asbuilt
