// SiteRegistration: a whole site in one frame (issue 21 item 5) — which pairs of scans to
// register (those whose world boxes overlap at the current or rough poses, or every pair:
// configurable), each pair registered by a function passed in (lines, ICP, targets: whichever
// method the caller plugs in), the pose graph over the links (pose_graph.hpp), and the result as
// one pose edit for the archive's pose history (storage/pose_history.hpp).
//
// The pair function gets the target and source scans and the initial target ← source from the
// current poses (identity where a scan has none); a failed pair (an error, not converged, below
// `min_overlap`) is reported with its reason and makes no link — never silently dropped.
// Thread-safety: RegisterSite calls the pair function on the calling thread, one pair at a time.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "algorithms/registration/pose_graph.hpp"
#include "storage/archive_meta.hpp"
#include "storage/pose_history.hpp"

namespace asbuilt {

struct SiteScan {
  std::uint32_t scan = 0;
  std::string name;
  RigidTransform world_from_scan;
  bool has_pose = true;  // false: no pose known (paired with every scan)
  bool has_box = false;
  std::array<double, 6> bbox_scanner{};
  bool fixed = false;
};

enum class SitePairs : std::uint8_t { kOverlappingBoxes, kAll };

struct SiteOptions {
  SitePairs pairs = SitePairs::kOverlappingBoxes;
  double box_margin_m = 0.5;  // boxes grown by this before the overlap test
  double min_overlap = 0;     // links whose registration overlaps less are not used
  PoseGraphOptions graph;
};

using PairRegistrar = std::function<Result<PairRegistration>(
    const SiteScan& target, const SiteScan& source, const RigidTransform& initial)>;

struct SitePairReport {
  std::uint32_t target = 0, source = 0;
  bool linked = false;  // its registration is a link of the graph
  std::string reason;   // why not, or the registration's warnings
  PairRegistration registration;
  // Its link was registered again from the adjusted poses (RegisterSite's `reregister`), and
  // `registration` is that one's.
  bool reregistered = false;
};

struct SiteResult {
  std::vector<SitePairReport> pairs;    // every pair tried, in order
  std::vector<std::size_t> link_pairs;  // for each graph link, its index in `pairs`
  PoseGraphResult graph;
  // Scans whose every path to a fixed scan crosses a link no cycle checks (a bridge) that was
  // found by a search over all poses (lines, a global alignment), not refined from the given
  // ones: in a symmetric scene such a link may be the symmetric pose, and nothing confirms it
  // (the simulated hall's stations 0 and 7 without poses: a half turn, unflagged, that put
  // scan 7 where scan 0 stands). They keep their poses; the caller flags them.
  std::vector<std::uint32_t> unconfirmed;
  PoseEdit edit;  // the adjusted poses of the connected, free, confirmed scans, as one version
};

// The scans of an archive as the site sees them; `fixed` lists the ids held (none: the first).
std::vector<SiteScan> SiteScansOf(const std::vector<ScanInfo>& scans,
                                  const std::vector<std::uint32_t>& fixed);

// Whether two scans' world boxes overlap, each grown by `margin` (true when either has no box
// or no pose: nothing rules the pair out).
bool BoxesOverlap(const SiteScan& a, const SiteScan& b, double margin);

// One pair's registration as a pose edit: the source scan moved to world_from_target ∘
// target_from_source, described "register scan 3 to scan 1 (icp, rms 1.2 mm)".
PoseEdit PairPoseEdit(std::uint32_t target, const RigidTransform& world_from_target,
                      std::uint32_t source, const PairRegistration& registration);

// A pair RegisterSite registers: indices into its scans, and the initial target ← source from
// the current poses (identity where either has none).
struct SitePair {
  std::size_t target = 0, source = 0;
  RigidTransform initial;
};
// The pairs RegisterSite tries, in its order: every pair (i < j) whose boxes overlap, or all.
std::vector<SitePair> SitePairsOf(const std::vector<SiteScan>& scans, const SiteOptions& options);

// kInvalidArgument for fewer than two scans; the pose graph's errors otherwise.
// `reregister` (seed 001's refinement after the coarse registration): after the first solve,
// each link the graph rejected or that leaves directions free (a degenerate pair) between two
// scans the graph determines is registered again, started from the adjusted relative pose; the
// new registration replaces the link (a failure keeps the old one) and the graph is solved again,
// whose χ² test judges it as any link. A link rejected because its pairwise start was off (an ICP
// local minimum, a degenerate pair biased by a start metres off along its free direction)
// then agrees; a wrong one is rejected again.
Result<SiteResult> RegisterSite(const std::vector<SiteScan>& scans,
                                const PairRegistrar& register_pair, const SiteOptions& options = {},
                                const PairRegistrar& reregister = nullptr);

}  // namespace asbuilt
