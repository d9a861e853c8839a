// Point-to-plane ICP: one scan's samples registered to another scan's surface (issue 21 stage 3;
// seed 001 §5.1 refines its feature registration by ICP in Meshlab, this is that step).
//
// Owns: the iteration — correspondences from the target's k-d tree (point_kdtree.hpp) rejected by
// distance (to the point and to its plane) and by the angle between normals; robust IRLS weights
// (algorithms/robust_weights.hpp, Tukey by default, the scale from the residuals' MAD); the
// linearised point-to-plane step of Chen & Medioni (1992) in the closed form of Low (2004, "Linear
// least-squares optimization for point-to-plane ICP"), a 6 × 6 solve, truncated in the directions
// the geometry does not constrain (Zhang, Kaess & Singh 2016, "On degeneracy of optimization-based
// state estimation"); coarse to fine (the correspondence distance shrinks stage by stage);
// convergence by the step size; and what the result is worth: RMS, overlap, the 6 × 6 information,
// warnings. RegisterScansIcp samples both scans out of the archive (scan_cloud.hpp) in bounded
// memory.
//
// The information matrix is over δ = (ω, t), the left perturbation target_from_source ←
// Exp(ω, t) ∘ target_from_source in the target frame: Σ w JᵀJ / σ², J = [(x × m)ᵀ, mᵀ] for a
// sample x (moved into the target frame) matched to a target point with normal m.
// Thread-safety: pure functions; correspondences are searched on the caller's TBB arena.
#pragma once

#include <cstdint>

#include "algorithms/registration/registration_types.hpp"
#include "algorithms/registration/scan_cloud.hpp"
#include "algorithms/robust_weights.hpp"
#include "storage/archive_meta.hpp"
#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

struct IcpOptions {
  // Correspondence distance of the first stage and of the last, metres; each stage's is the
  // previous one's × stage_factor until max_distance_end (set the start to the initial pose's
  // uncertainty: a 5° turn moves a point 10 m away by 0.9 m).
  double max_distance_start = 1.0;
  double max_distance_end = 0.05;
  double stage_factor = 0.5;
  // A sample corresponds to its nearest target point when that lies within the stage's distance
  // plus this gap and the point-to-plane residual within the stage's distance: the gap is the
  // target's point spacing where it is sparsest (a 0.25° grid spaces points 9 cm apart at 20 m).
  double max_point_gap = 0.2;
  int max_iterations = 40;  // per stage
  double max_normal_angle_degrees = 45;
  RobustEstimator estimator = RobustEstimator::kTukey;
  double min_scale = 2e-4;  // floor of the robust residual scale, metres (noiseless data)
  // Each stage but the last floors the robust scale at this × its correspondence distance, so
  // that Tukey's cut-off (4.685 scales) reaches the distance: where one surface already fits —
  // the ground under a monument station, 90 % of the samples — the residuals' MAD is its noise
  // (0.5 mm), every other surface is an outlier at the start and stays where the start put it
  // (a riser 0.1 m off in y stayed 93 mm off, a turn of 2° stayed). The last stage takes the
  // MAD scale alone, as before, from a pose those stages brought within millimetres.
  double scale_floor_per_distance = 1 / kTukeyEfficiencyConstant;
  // A stage has converged when a step turns by less than this and moves by less than this.
  double converged_rotation_degrees = 2e-4;
  double converged_translation = 2e-5;
  // Warnings: overlap below `low_overlap`; degenerate when the smallest eigenvalue of the 6 × 6
  // (rotation scaled by the samples' spread, about their centroid) is below `degenerate_ratio`
  // of the largest — such directions are also left out of each step. A ratio, not the noise's
  // expected error σ/√λ: along a weak direction the error is the other surfaces' systematic
  // pull over λ, not the noise's. Measured on monument pairs (stations in a row, x pinned by
  // small faces only): x came out 0.2, 1.1, 3.4, 4.4, 5.1 and 10.5 mm off from any start while
  // σ/√λ said 0.05–0.33 mm (4–70× less); error × ratio stayed under 4e-6 m, so the ratio 2e-3
  // bounds that error near the 2 mm target, and σ/√λ bounds nothing (a corridor's normal noise
  // alone gives σ/√λ = 0.3 mm along its free length). The warning says both.
  double low_overlap = 0.2;
  double degenerate_ratio = 2e-3;
  std::uint64_t min_correspondences = 30;  // fewer: no registration, the initial pose returned
  // The result's information counts the kept correspondences as as many independent samples
  // as the cells of this edge (metres, target frame) they occupy: Σ w JᵀJ / σ² × cells / kept.
  // Their errors are not independent: each target normal is the PCA of a 5 × 5 grid window (the
  // `normals` layer), 0.44 m across at 10 m on a 0.5° grid, and a source sample is the centroid
  // of a voxel of such points, so residuals within that footprint share their normal's and
  // centroid's error. Measured (SlowIcpInformation, 4-station hall and pipe rack from 0.3° /
  // 5 cm, errors against the simulator's truth): the hall's median eᵀIe 51 with every
  // correspondence independent, 49 / 18.6 / 6.5 / 2.2 for cells of 0.1 / 0.25 / 0.5 / 1 m;
  // χ²(6)'s median is 5.35. 0: each correspondence independent.
  double information_cell = 0.5;
};

// Registers `source` to `target` from `initial` (target ← source). REQUIRES: both clouds carry a
// normal per point. Never fails: a pair it cannot register comes back with converged = false and
// its warnings.
PairRegistration RegisterPointToPlane(const ScanCloud& source, const ScanCloud& target,
                                      const RigidTransform& initial, const IcpOptions& options);

// What the memory budget is divided by: a source sample (its voxel entry, 24 bytes of cloud, its
// correspondence of 56 and 8 of bookkeeping) and a target point (voxel entry, cloud, ~16 of tree).
inline constexpr std::size_t kIcpSourceSampleBytes = kVoxelEntryBytes + 88;
inline constexpr std::size_t kIcpTargetPointBytes = kVoxelEntryBytes + 40;

struct ScanIcpOptions {
  IcpOptions icp;
  std::uint64_t memory_bytes = std::uint64_t{1} << 30;  // both samples, their maps and the tree
  std::size_t source_samples = 100'000;                 // the source's voxel sample, at most
  std::size_t target_points = 2'000'000;                // the target's, at most (and by memory)
  double voxel = 0.01;  // first voxel edge of both samples (each coarsens to its bound)
};

// The voxel samples of both scans RegisterScansIcp registers (their `normals` layers where
// present): the source's at most `source_samples`, the target's at most `target_points` and what
// the memory budget leaves. kInvalidArgument when the budget holds fewer than 10 000 target
// points; the store's errors as ScanReader gives them.
struct IcpSamples {
  ScanCloud source, target;
};
Result<IcpSamples> SampleScansForIcp(const TileStore& store, const ScanInfo& source,
                                     const ScanInfo& target, const ScanIcpOptions& options);

// SampleScansForIcp, then RegisterPointToPlane.
Result<PairRegistration> RegisterScansIcp(const TileStore& store, const ScanInfo& source,
                                          const ScanInfo& target, const RigidTransform& initial,
                                          const ScanIcpOptions& options);

// The initial guess the archive's poses give: target ← world ← source.
Result<RigidTransform> PoseInitialGuess(const ScanInfo& source, const ScanInfo& target);

}  // namespace asbuilt
