#include "algorithms/registration/site_register.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace asbuilt {
namespace {

using Clock = std::chrono::steady_clock;

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

Result<std::vector<ScanInfo>> SiteScansChosen(const std::vector<ScanInfo>& all,
                                              const SiteRegisterOptions& o) {
  auto named = [&all](std::uint32_t id) {
    return std::any_of(all.begin(), all.end(), [id](const ScanInfo& s) { return s.id == id; });
  };
  for (const std::uint32_t id : o.scans)
    if (!named(id)) return Status::InvalidArgument("--scans: no scan " + std::to_string(id));
  for (const std::uint32_t id : o.fixed)
    if (!named(id) ||
        (!o.scans.empty() && std::find(o.scans.begin(), o.scans.end(), id) == o.scans.end()))
      return Status::InvalidArgument("--fixed: scan " + std::to_string(id) +
                                     " is not a scan of the site");
  std::vector<ScanInfo> chosen;
  for (const ScanInfo& s : all)
    if (o.scans.empty() || std::find(o.scans.begin(), o.scans.end(), s.id) != o.scans.end())
      chosen.push_back(s);
  if (chosen.size() < 2)
    return Status::InvalidArgument("a site needs two scans or more, got " +
                                   std::to_string(chosen.size()));
  return chosen;
}

void NoteLoops(SiteRegisterResult& r) {
  for (const PoseGraphCycleReport& c : r.site.graph.cycles) {
    // A link free along a direction carries an arbitrary offset along it around the cycle.
    if (c.has_rejected_link || c.has_free_link) continue;
    r.worst_loop_deg_pairwise = std::max(r.worst_loop_deg_pairwise, c.closure_rotation_deg);
    r.worst_loop_mm_pairwise = std::max(r.worst_loop_mm_pairwise, c.closure_translation_mm);
    r.worst_loop_deg_adjusted = std::max(r.worst_loop_deg_adjusted, c.worst_rotation_deg_after);
    r.worst_loop_mm_adjusted = std::max(r.worst_loop_mm_adjusted, c.worst_translation_mm_after);
  }
  for (const PoseGraphFreeMode& m : r.site.graph.undetermined) {
    std::string scans;
    for (const std::uint32_t scan : m.scans)
      scans += (scans.empty() ? "" : ", ") + std::to_string(scan);
    Vec3 d = m.direction;
    for (double& v : d)
      if (std::abs(v) < 0.005) v = 0;  // no "-0.00"
    char direction[96];
    std::snprintf(direction, sizeof direction, "%s (%.2f, %.2f, %.2f)",
                  m.turn ? "a turn about the axis" : "a translation along", d[0], d[1], d[2]);
    r.flags.push_back(
        (m.scans.size() == 1 ? "scan " : "scans ") + scans + ": " +
        (m.dimensions > 1 ? std::to_string(m.dimensions) + " directions, e.g. " : "") + direction +
        ", determined by no link (each is degenerate along it): no pose written");
  }
  for (const std::uint32_t scan : r.site.unconfirmed)
    r.flags.push_back("scan " + std::to_string(scan) +
                      ": its pose rests on one link, found by a search over all poses (lines or a "
                      "global alignment), that no loop checks: a symmetric scene can make such a "
                      "pose wrong; no pose written (register it to a third scan, or give it a "
                      "rough pose)");
  for (const std::uint32_t scan : r.site.graph.disconnected)
    r.flags.push_back("scan " + std::to_string(scan) +
                      " is joined to no fixed scan by a link: its pose is not determined");
  // Many links rejected: the pairs disagree among themselves (a symmetric or periodic scene
  // whose pairs took different symmetric poses), so the links left may agree on a wrong pose.
  const auto rejected = std::count_if(r.site.graph.links.begin(), r.site.graph.links.end(),
                                      [](const PoseGraphLinkReport& l) { return l.rejected; });
  if (rejected > 0 && 3 * rejected > static_cast<long>(r.site.graph.links.size()))
    r.flags.push_back(std::to_string(rejected) + " of " +
                      std::to_string(r.site.graph.links.size()) +
                      " links rejected by the pose graph: the pairs disagree (a symmetric scene?)");
  for (const PoseGraphLinkReport& l : r.site.graph.links)
    if (l.rejected)
      r.notes.push_back("link " + std::to_string(l.target) + " <- " + std::to_string(l.source) +
                        " rejected by the pose graph: " + l.note);
}

Result<PairOutcome> Registered(const RegisteredPairs& registered, std::uint32_t target,
                               std::uint32_t source) {
  const auto found = registered.find({target, source});
  if (found == registered.end())
    return Status::Internal("pair " + std::to_string(target) + " <- " + std::to_string(source) +
                            " was registered by no worker");
  if (!found->second.status.ok()) return found->second.status;
  return found->second.outcome;
}

// A pair's outcome as a link: every doubt refuses it (BadInput naming the flags), an ambiguous
// match too: in a periodic scene (the simulated hall's bays) the ambiguous pairs agree with one
// another around a cycle on the same wrong shift, so the pose graph's cycles cannot catch them.
// Degenerate alone: the link is taken for the directions it determines (its information holds
// nothing along the free ones); the pose graph says which scans stay free. The outcome goes to
// r.outcomes.
Result<PairRegistration> AsLink(std::uint32_t target, std::uint32_t source, PairOutcome outcome,
                                const SiteRegisterOptions& options, SiteRegisterResult& r) {
  std::vector<std::string> flags = FlagsOf(outcome.registration);
  PairRegistration registration = outcome.registration;
  if (options.link_degenerate_pairs && OnlyDegenerate(flags, registration)) {
    r.notes.push_back("link " + std::to_string(target) + " <- " + std::to_string(source) +
                      " taken for the directions it fixes: " + flags.front());
    flags.clear();
  }
  r.outcomes.emplace(std::make_pair(target, source), std::move(outcome));
  if (!flags.empty() && !options.accept_flagged_pairs) {
    std::string text = "flagged:";
    for (const std::string& f : flags)
      text += " " + f + ";";
    text.pop_back();
    return Status::BadInput(text);
  }
  return registration;
}

}  // namespace

Result<std::vector<SitePairJob>> SitePairJobs(const std::vector<ScanInfo>& all,
                                              const SiteRegisterOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, SiteScansChosen(all, options));
  std::vector<SitePairJob> jobs;
  for (const SitePair& pair : SitePairsOf(SiteScansOf(scans, options.fixed), options.site))
    jobs.push_back({scans[pair.target], scans[pair.source], pair.initial});
  return jobs;
}

Result<PairOutcome> RegisterSitePair(const TileStore& store, const SitePairJob& job,
                                     const SiteRegisterOptions& options, ScanFeatureCache* cache) {
  PairRegisterOptions pair = options.pair;
  pair.progress = ProgressMode::kNone;
  return RegisterScanPair(store, job.source, job.target, job.initial, pair, cache);
}

bool OnlyDegenerate(const std::vector<std::string>& flags, const PairRegistration& r) {
  // Not after a global alignment: where ICP cannot pin its pose in one direction it may be wrong
  // in the others too — around the monument 2 of 12 such pairs were 12.6° and 89.9° off along
  // the directions they fix (the pyramid's quarter turns).
  if (r.method.starts_with("fpfh")) return false;
  return !flags.empty() && !r.free_directions.empty() && r.converged &&
         std::all_of(flags.begin(), flags.end(), [](const std::string& f) {
           return f.starts_with("icp: degenerate") || f.starts_with("degenerate");
         });
}

Result<SiteRegisterResult> RegisterArchiveSite(const TileStore& store,
                                               const std::vector<ScanInfo>& all,
                                               const SiteRegisterOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, SiteScansChosen(all, options));
  std::map<std::uint32_t, const ScanInfo*> by_id;
  for (const ScanInfo& s : scans)
    by_id[s.id] = &s;
  SiteRegisterResult result;
  ScanFeatureCache cache;
  ProgressReporter progress("site pairs", scans.size() * (scans.size() - 1) / 2, "pairs",
                            options.pair.progress, stderr);
  PairRegisterOptions pair = options.pair;
  pair.progress = ProgressMode::kNone;  // one bar for the site: its pairs
  double graph_start = 0;
  const auto start = Clock::now();
  const PairRegistrar registrar = [&](const SiteScan& target, const SiteScan& source,
                                      const RigidTransform& initial) -> Result<PairRegistration> {
    auto outcome = options.registered
                       ? Registered(*options.registered, target.scan, source.scan)
                       : RegisterScanPair(store, *by_id.at(source.scan), *by_id.at(target.scan),
                                          initial, pair, &cache);
    progress.Advance(1);
    graph_start = Since(start);
    if (!outcome.ok()) return outcome.status();
    return AsLink(target.scan, source.scan, std::move(*outcome), options, result);
  };
  // The second pass: ICP alone from the adjusted poses (good to millimetres).
  PairRegisterOptions again = pair;
  again.method = PairMethod::kIcp;
  again.icp.icp.max_distance_start = pair.refine_distance;
  const PairRegistrar reregistrar =
      [&](const SiteScan& target, const SiteScan& source,
          const RigidTransform& adjusted) -> Result<PairRegistration> {
    auto outcome = RegisterScanPair(store, *by_id.at(source.scan), *by_id.at(target.scan), adjusted,
                                    again, &cache);
    if (!outcome.ok()) return outcome.status();
    SiteRegisterResult scratch;  // the first registration's outcome stays the pair's
    auto link = AsLink(target.scan, source.scan, std::move(*outcome), options, scratch);
    result.notes.push_back("link " + std::to_string(target.scan) + " <- " +
                           std::to_string(source.scan) +
                           " registered again by ICP from the adjusted poses: " +
                           (link.ok() ? "the link replaced, judged by the graph again"
                                      : "kept as it was (" + link.status().message() + ")"));
    return link;
  };
  ASBUILT_ASSIGN_OR_RETURN(result.site,
                           RegisterSite(SiteScansOf(scans, options.fixed), registrar, options.site,
                                        options.reregister_links ? reregistrar : PairRegistrar{}));
  progress.Finish();
  result.pair_seconds = graph_start;
  result.graph_seconds = Since(start) - graph_start;
  NoteLoops(result);
  return result;
}

}  // namespace asbuilt
