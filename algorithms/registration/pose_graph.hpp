// PoseGraph: the global adjustment of a site's scan poses from its pairwise registrations (issue
// 21 item 5) — nodes are scans with world poses, links PairRegistrations (target ← source with a
// 6 × 6 information), solved as robust nonlinear least squares with Ceres (Agarwal, Mierle et
// al., Ceres Solver; the pose-graph formulation of Grisetti, Kümmerle, Stachniss, Burgard, "A
// tutorial on graph-based SLAM", IEEE ITS Magazine 2010, eq. 30: e_ij = log(Z_ij⁻¹ X_i⁻¹ X_j)).
//
// The steps: (1) each link is voted on by the triangles it closes (link_graph.hpp) and the poses
// are chained along a spanning tree of the most consistent links from the fixed scans (unless
// `start_from_given`); (2) Ceres minimises Σ ρ(‖L_ijᵀ e_ij‖²) over the free poses (unit
// quaternion and translation each; ρ Cauchy or Huber), the fixed ones held; (3) from there plain
// least squares, and the link with the largest χ² = e_ijᵀ Ω_ij e_ij above `reject_chi2` is
// rejected and (3) repeated, until none is (Baarda's data snooping, one link at a time) — a link
// whose removal would cut the graph is never rejected, only flagged. So one bad link cannot bend
// the site: ρ keeps it from dragging the start, the test takes it out and names it, and the
// final poses are the least-squares fit of the links kept.
//
// The residual e = (rotation vector, translation) of E = Z⁻¹ ∘ (X_target⁻¹ ∘ X_source): the
// correction applied on the source side (X_target⁻¹ ∘ X_source = Z ∘ E, so in the source's frame);
// PairRegistration::information, over a correction on the target side, is carried over to it
// (Bᵀ Ω B, B the first-order map between the two corrections at Z). All-zero
// information is weighted as identity-shaped: Ω = diag(1/σ_r² ×3, 1/σ_t² ×3).
//
// Reports: per link the discrepancy (degrees, millimetres) at the given and at the adjusted
// poses, and its χ²; per independent cycle (one per link off the spanning tree) the closure error
// of the pairwise transforms composed around it — what chaining the links leaves — and, after the
// adjustment, the largest discrepancy of a link of the cycle (the share of the misclosure the
// worst link still carries); scans not connected to a fixed scan, which keep their poses.
// Thread-safety: pure function (Ceres runs single-threaded on the calling thread).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "algorithms/registration/registration_types.hpp"
#include "storage/rigid_transform.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct PoseGraphNode {
  std::uint32_t scan = 0;
  RigidTransform world_from_scan;
  bool fixed = false;  // held at its pose; when no node is fixed, the first is
};

struct PoseGraphLink {
  std::uint32_t target = 0, source = 0;  // scan ids of two nodes
  PairRegistration registration;
};

enum class RobustLoss : std::uint8_t { kNone, kHuber, kCauchy };

struct PoseGraphOptions {
  RobustLoss loss = RobustLoss::kCauchy;
  double loss_scale = 3;  // in whitened units (standard deviations)
  // The identity-shaped information of links that give none: σ of rotation (radians) and
  // translation (metres).
  double unweighted_sigma_rad = 1e-3, unweighted_sigma_m = 1e-3;
  double reject_chi2 = 22.46;     // χ²(6 dof) at 99.9 %
  bool start_from_given = false;  // false: start from the poses chained along the spanning tree
  // A triangle of links closes when its composed transform is within these of the identity.
  double triangle_rotation_deg = 1, triangle_translation_m = 0.05;
  int max_iterations = 200;
  // A direction of the adjusted graph (rotations scaled by the scans' spread) whose eigenvalue of
  // JᵀJ is under this share of the largest is free; a scan moves along it when its part of the
  // unit eigenvector is over `free_share`. Zeroed free directions give ~1e-16; the weakest
  // direction ICP keeps is 2e-3 of its link's largest.
  double free_ratio = 1e-9, free_share = 0.05;
};

struct PoseGraphLinkReport {
  std::uint32_t target = 0, source = 0;
  double rotation_deg_before = 0, translation_mm_before = 0;  // at the given poses
  double rotation_deg_after = 0, translation_mm_after = 0;    // at the adjusted poses
  double chi2_after = 0;
  int triangles_closed = 0, triangles_open = 0;
  bool rejected = false;   // taken out of the adjustment
  bool unchecked = false;  // a bridge: no cycle checks it (never rejected)
  std::string note;        // why rejected, or what is doubtful
};

struct PoseGraphCycleReport {
  std::vector<std::uint32_t> scans;  // around the cycle
  std::vector<std::size_t> links;    // indices into the links, the closing link last
  bool through_fixed = false;        // closes through two fixed scans
  bool has_rejected_link = false;
  bool has_free_link = false;  // a link of it leaves a direction free: its closure is no check
  double closure_rotation_deg = 0, closure_translation_mm = 0;  // pairwise, composed
  double worst_rotation_deg_after = 0, worst_translation_mm_after = 0;
};

// Directions the links leave free, of one kind: the scans that move along them (their share of a
// mode over `free_share`), whether they are translations (world direction) or turns (world
// axis), one of them and how many.
struct PoseGraphFreeMode {
  std::vector<std::uint32_t> scans;
  bool turn = false;
  Vec3 direction{0, 0, 0};  // of the first such mode
  int dimensions = 1;       // free modes of this kind joined (any basis of the free space)
};

struct PoseGraphResult {
  std::vector<PoseGraphNode> nodes;  // adjusted (disconnected ones as given)
  std::vector<PoseGraphLinkReport> links;
  std::vector<PoseGraphCycleReport> cycles;
  std::vector<std::uint32_t> disconnected;  // scans no link path joins to a fixed scan
  // Directions no link determines: the links' information (free directions left out) leaves the
  // adjusted graph's normal equations singular along them — the scans of a row whose every link
  // is degenerate along the row move together. Their poses are not determined (flagged, not
  // written by the site).
  std::vector<PoseGraphFreeMode> undetermined;
  int solves = 0, iterations = 0;
  double initial_cost = 0, final_cost = 0;
  bool converged = false;
  std::string solver_summary;  // Ceres' one-line report of the last solve
};

// kInvalidArgument for a link naming a scan that is no node, a link from a scan to itself, a
// scan listed twice, or a non-finite pose or information.
Result<PoseGraphResult> AdjustPoseGraph(const std::vector<PoseGraphNode>& nodes,
                                        const std::vector<PoseGraphLink>& links,
                                        const PoseGraphOptions& options = {});

}  // namespace asbuilt
