// Global initial alignment of two scans that have no pose to start from and no planes to make
// lines of (a statue, a bunny): FPFH features (Rusu, Blodow & Beetz 2009, "Fast Point Feature
// Histograms for 3D registration") matched by PCL's SampleConsensusPrerejective (Buch, Kraft,
// Kämäräinen, Petersen & Krüger 2013, "Pose estimation using local structure-specific shape and
// appearance context"), then refined by point-to-plane ICP (icp.hpp). PCL is the well-kept
// implementation of both; its headers stay inside global_alignment.cpp.
//
// Owns: the scale of the search (one voxel edge from the clouds' size sets the feature
// and inlier radii), running the prerejective RANSAC, and the pose-less path of
// `register --method auto` (RegisterScansWithoutPose: sample, align globally, refine by ICP,
// check what both scanners saw). The search tries every rotation, so a symmetric scene fits a
// wrong one as well as the truth, or better: two stations on two sides of a four-sided monument
// each see one face and the ground, and a quarter turn lays one view onto the other (overlap
// near 1) where the truth overlaps only on the ground. What tells them apart is visibility
// (candidate_check.hpp): under the quarter turn what one scanner saw in front of its face lies in
// front of the other's face, where that scanner saw through (the monument's pair 3 ← 5 came back
// a quarter turn off, unflagged, before this check).
// Thread-safety: pure functions, except that PCL's RANSAC draws from the C library's rand():
// AlignGlobally seeds it (srand) with `seed`, so two calls on other threads at once interfere.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "algorithms/registration/candidate_check.hpp"
#include "algorithms/registration/icp.hpp"
#include "algorithms/registration/registration_types.hpp"
#include "algorithms/registration/scan_cloud.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct GlobalAlignmentOptions {
  // The features' voxel edge, metres; 0: the target's bounding-box diagonal / diagonal_divisions.
  double voxel = 0;
  double diagonal_divisions = 50;
  double feature_radius = 6;      // × voxel (FPFH)
  double inlier_distance = 1.5;   // × voxel
  double inlier_fraction = 0.25;  // of the source's feature points, to accept a pose
  double similarity = 0.9;        // edge-length similarity of the polygonal prerejection
  int correspondence_randomness = 5;
  int max_iterations = 10'000;  // of one round of RANSAC
  // RegisterScansWithoutPose: up to `rounds` rounds (seeds seed, seed + 1, ...), each refined by
  // ICP; it stops at the first whose ICP converges with at least `accept_overlap` and no more
  // conflicts than the check's max_conflicts.
  int rounds = 6;
  double accept_overlap = 0.5;
  std::size_t max_feature_points = 10'000;  // per cloud: the voxel grows to keep within it
  unsigned seed = 1;
};

struct GlobalAlignment {
  RigidTransform target_from_source;
  bool found = false;                                  // a pose met the inlier fraction
  double voxel = 0;                                    // the voxel edge used
  double inlier_fraction = 0;                          // of the source's feature points
  std::uint64_t source_points = 0, target_points = 0;  // feature points
  double seconds = 0;
};

// Aligns `source` to `target` (both with normals) without an initial pose. kInvalidArgument for
// a cloud of fewer than 10 points.
Result<GlobalAlignment> AlignGlobally(const ScanCloud& source, const ScanCloud& target,
                                      const GlobalAlignmentOptions& options);

// The ICP of RegisterPointToPlane scaled to a global alignment's voxel: from 2 voxels down to
// 1/8 of one, with a point gap of one voxel.
IcpOptions IcpAfterGlobal(double voxel);

// The rounds over two clouds (both with normals, scanners at their origins): each round's
// global pose refined by ICP (`icp`, scaled by IcpAfterGlobal), then its conflicts
// (CheckVisibility with `check`). The best: a pose found, then one within check.max_conflicts,
// then the largest overlap. Its method is "fpfh+icp"; no pose found is a warning (and not
// converged), more conflicts than check.max_conflicts too (ConflictWarning). kInvalidArgument as
// AlignGlobally.
Result<PairRegistration> AlignWithoutPose(const ScanCloud& source, const ScanCloud& target,
                                          const GlobalAlignmentOptions& global,
                                          const IcpOptions& icp,
                                          const CandidateCheckOptions& check = {});

// `register --method auto` for a pair without a pose: both scans sampled (scan_cloud.hpp, from a
// 1 mm voxel up to `icp.source_samples` / `icp.target_points`), then AlignWithoutPose.
Result<PairRegistration> RegisterScansWithoutPose(const TileStore& store, const ScanInfo& source,
                                                  const ScanInfo& target,
                                                  const GlobalAlignmentOptions& global,
                                                  const ScanIcpOptions& icp,
                                                  const CandidateCheckOptions& check = {});

}  // namespace asbuilt
