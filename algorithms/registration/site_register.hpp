// SiteRegister: `asbuilt register --site` — an archive's scans registered pair by pair with the
// method of pair_register.hpp, the pairs joined by the pose graph (site_registration.hpp), and
// what the adjustment did to the loops.
//
// Owns: the pair function the site pipeline calls (each scan's planes and lines found once,
// ScanFeatureCache), the rule that a flagged pair makes no link (its flags are its reason, unless
// the caller accepts flagged pairs; one flagged only degenerate links along the directions it
// fixes), and the site's own flags: scans left disconnected or free along a direction no link
// fixes, and more than a third of the links rejected by the pose graph (each rejected link is
// also a note).
// Thread-safety: one call per store at a time on the calling thread.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "algorithms/registration/pair_register.hpp"
#include "algorithms/registration/site_registration.hpp"

namespace asbuilt {

// A pair registered elsewhere (a worker of a distributed site): its outcome or its failure.
struct RegisteredPair {
  Status status;
  PairOutcome outcome;
};
using RegisteredPairs = std::map<std::pair<std::uint32_t, std::uint32_t>, RegisteredPair>;

struct SiteRegisterOptions {
  PairRegisterOptions pair;
  SiteOptions site;
  std::vector<std::uint32_t> scans;   // the scans of the site; empty: every scan of the archive
  std::vector<std::uint32_t> fixed;   // held at their poses; empty: the first scan
  bool accept_flagged_pairs = false;  // flagged pairs become links all the same
  // A pair flagged only as degenerate becomes a link for the directions it determines (ICP's
  // information without the free ones); scans no link fixes along a direction are then flagged.
  bool link_degenerate_pairs = true;
  // After the first solve, a link the pose graph rejected or one free along a direction is
  // registered again by ICP (from `pair.refine_distance`, the visibility check after it) started
  // from the adjusted relative pose, and the graph solved again (RegisterSite's `reregister`).
  bool reregister_links = true;
  // The pairs already registered, by (target, source) id (tools/cluster/cluster_site.hpp): taken
  // instead of registering them here; a pair the site tries that is missing is kInternal.
  const RegisteredPairs* registered = nullptr;
};

// One pair a site registration registers: its scans and the initial target ← source.
struct SitePairJob {
  ScanInfo target, source;
  RigidTransform initial;
};

struct SiteRegisterResult {
  SiteResult site;
  // Per pair tried (target, source): what its registration did, where it ran.
  std::map<std::pair<std::uint32_t, std::uint32_t>, PairOutcome> outcomes;
  // Over the cycles without a rejected link: the worst closure error of the pairwise links
  // composed around the cycle, and the worst link discrepancy after the adjustment.
  double worst_loop_deg_pairwise = 0, worst_loop_mm_pairwise = 0;
  double worst_loop_deg_adjusted = 0, worst_loop_mm_adjusted = 0;
  // Scans the links leave disconnected (their poses unknown); more than a third of the links
  // rejected by the pose graph (the pairs disagree).
  std::vector<std::string> flags;
  std::vector<std::string> notes;  // links the pose graph rejected (taken out, not used)
  double pair_seconds = 0, graph_seconds = 0;
};

// Whether a pair with these flags (FlagsOf) links along the directions it determines: every
// flag is ICP's degenerate warning, ICP named the free directions, it converged, and its start
// was not a global alignment (method fpfh+icp: such a pose may be wrong in the fixed directions
// too).
bool OnlyDegenerate(const std::vector<std::string>& flags, const PairRegistration& r);

// kInvalidArgument for a scan id or fixed id not in `scans`, or fewer than two scans; the site
// pipeline's errors otherwise. Pairs that fail are reported in the result, not errors.
Result<SiteRegisterResult> RegisterArchiveSite(const TileStore& store,
                                               const std::vector<ScanInfo>& scans,
                                               const SiteRegisterOptions& options);

// The pairs RegisterArchiveSite registers, in its order (its errors for a bad choice of scans).
Result<std::vector<SitePairJob>> SitePairJobs(const std::vector<ScanInfo>& scans,
                                              const SiteRegisterOptions& options);
// One of them registered as RegisterArchiveSite registers it (its bar off).
Result<PairOutcome> RegisterSitePair(const TileStore& store, const SitePairJob& job,
                                     const SiteRegisterOptions& options, ScanFeatureCache* cache);

}  // namespace asbuilt
