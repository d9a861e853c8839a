// The values registration passes between its stages (seed 001 §4.3): planes found by Gauss-map
// clustering, the lines where two of them meet, matches of lines, and the result of registering
// one cloud to another.
//
// Frames: a plane or line is in the frame of the points it came from (a scan's scanner frame, a
// mesh's or model's file frame). A PairRegistration maps the source's frame into the target's.
// Thread-safety: value types.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "storage/rigid_transform.hpp"

namespace asbuilt {

// A plane cluster (seed 001 §4.3.1, Chen & Chen): normal·p + offset = 0, the normal towards the
// side its points were seen from.
struct SupportedPlane {
  Vec3 normal{0, 0, 1};
  double offset = 0;
  Vec3 centroid{0, 0, 0};
  std::uint64_t points = 0;      // the cluster's size
  double rms = 0;                // of its points' distances to the plane, metres
  double mean_confidence = 0;    // of its points' planarity k_p (seed 001 eq 4.2)
  std::array<double, 6> bbox{};  // of its points: xmin ymin zmin xmax ymax zmax
};

// A line where two supported planes meet, clipped to where both are supported.
struct PlaneLine {
  Vec3 point{0, 0, 0};      // the line's point nearest the origin (seed 001's a_n, x_n)
  Vec3 direction{0, 0, 1};  // unit, normal(plane_a) × normal(plane_b) normalised (b̂_n, ŷ_n)
  Vec3 start{0, 0, 0}, end{0, 0, 0};       // the supported segment, start + s·direction, s ≥ 0
  std::uint32_t plane_a = 0, plane_b = 0;  // indices into the plane list the line came from
  double angle_degrees = 0;                // between the two planes' normals, (0, 180)
};

// A line of the source (the cloud being moved) matched to a line of the target, by index.
struct LineMatch {
  std::uint32_t source = 0, target = 0;
};

// One cloud registered to another: target ← source, and how well it holds.
struct PairRegistration {
  RigidTransform target_from_source;
  std::string method;  // "lines", "icp", "targets", ...
  int iterations = 0;
  bool converged = false;
  double residual_rms = 0;            // metres, over the correspondences kept
  std::uint64_t correspondences = 0;  // matched lines, targets or point pairs kept
  // Each kept correspondence's residual after registration, metres, in the order of the method's
  // correspondences (matched lines: the RMS line-to-line distance over the source segment;
  // targets: the centre's distance); empty where the method keeps none by name (ICP).
  std::vector<double> residuals;
  double overlap = 0;  // fraction of the source's samples with a correspondence
  // The link's information (inverse covariance) over δ = (rotation vector ω, translation τ) of a
  // correction on the target side, target_from_source ← Exp(δ)·target_from_source (a source
  // point q = T·p moves by ω × q + τ), row-major 6 × 6, for the pose graph; all zero where the
  // method gives none.
  std::array<double, 36> information{};
  // The directions the method left undetermined, unit vectors over the same δ = (ω, τ): ICP's
  // degenerate directions, cut out of its steps, so the pose along them is the start's, not a
  // measurement, and `information` holds nothing along them. The pose graph takes such a link
  // for the directions it fixes; a scan that no link fixes along one is flagged (pose_graph.hpp).
  std::vector<std::array<double, 6>> free_directions;
  // What makes the result doubtful, said in words (a degenerate geometry, low overlap, ...);
  // empty when none. A flagged result is never silently taken as good.
  std::vector<std::string> warnings;
};

}  // namespace asbuilt
