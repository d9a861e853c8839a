// LinkGraph: the structure of a site's pairwise registrations as a graph — scans are nodes,
// registrations links — for the pose graph (pose_graph.hpp): how consistent each link is with
// the triangles it closes, a spanning tree that takes the most consistent links first, the poses
// chained along it from the fixed scans, and the graph's independent cycles (one per link off
// the tree, the fundamental cycles).
//
// Why triangles: a link that disagrees with every pair of links closing a triangle with it is
// the likely wrong one (a registration that converged to a false match); taking it last keeps it
// out of the tree that seeds the adjustment, so the adjustment starts near the truth and its
// robust loss can tell the wrong link off. (Zach, Klopschitz, Pollefeys, "Disambiguating visual
// relations using loop constraints", CVPR 2010, reason the same way over cycles of relations.)
// Thread-safety: value types and pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "storage/rigid_transform.hpp"

namespace asbuilt {

// One link between node indices: target ← source.
struct GraphLink {
  std::size_t target = 0, source = 0;
  RigidTransform target_from_source;
  double weight = 0;  // ties of consistency are broken by weight, larger first
  // Directions the link does not determine (PairRegistration::free_directions, over the
  // target-side correction δ = (ω, τ)): its transform along them is no measurement.
  std::vector<std::array<double, 6>> free;
};

// A link's discrepancy with poses: the angle (degrees) and distance (metres) between the link's
// transform and target⁻¹ ∘ source — along the directions it determines: the correction
// δ = log(relative ∘ Z⁻¹) with its components along `free` taken out (to first order).
struct LinkDiscrepancy {
  double rotation_deg = 0, translation_m = 0;
};
LinkDiscrepancy Discrepancy(const GraphLink& link, const RigidTransform& world_from_target,
                            const RigidTransform& world_from_source);

// For each link, the triangles it closes with two other links: how many close within the
// tolerances, how many do not.
struct TriangleVotes {
  int closed = 0, open = 0;
};
std::vector<TriangleVotes> VoteByTriangles(std::size_t nodes, const std::vector<GraphLink>& links,
                                           double rotation_tolerance_deg,
                                           double translation_tolerance_m);

// A spanning forest grown from the fixed nodes (Kruskal, links in the order of `rank`, best
// first; the fixed nodes count as joined already, so no path of the tree runs between two of
// them) and the poses chained along it: a node reached from a fixed node gets
// world_from_fixed ∘ the links' transforms along its path.
struct SpanningTree {
  std::vector<bool> in_tree;                       // per link
  std::vector<std::optional<std::size_t>> up;      // per node: the tree link towards a fixed node
  std::vector<std::optional<std::size_t>> parent;  // per node: the node at its other end
  std::vector<int> depth;                          // links from the fixed node; −1: unreached
  std::vector<RigidTransform> chained;             // per node (unreached: as given)
};
SpanningTree GrowSpanningTree(const std::vector<RigidTransform>& poses,
                              const std::vector<bool>& fixed, const std::vector<GraphLink>& links,
                              const std::vector<std::size_t>& rank);

// The fundamental cycle a link off the tree closes: the nodes around it from the link's target
// along the tree to its source, the links of the cycle (the closing link last), and whether the
// tree path passes through the fixed frame (the two ends hang from different fixed nodes).
struct GraphCycle {
  std::vector<std::size_t> nodes, links;
  bool through_fixed = false;
};
std::vector<GraphCycle> FundamentalCycles(const SpanningTree& tree,
                                          const std::vector<GraphLink>& links);

}  // namespace asbuilt
