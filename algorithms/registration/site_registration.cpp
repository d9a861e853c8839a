#include "algorithms/registration/site_registration.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <optional>
#include <set>

namespace asbuilt {

std::vector<SiteScan> SiteScansOf(const std::vector<ScanInfo>& scans,
                                  const std::vector<std::uint32_t>& fixed) {
  std::vector<SiteScan> site;
  for (const ScanInfo& s : scans) {
    SiteScan scan;
    scan.scan = s.id;
    scan.name = s.name;
    const auto pose = FromPose(s.pose);
    scan.has_pose = pose.ok();
    if (pose.ok()) scan.world_from_scan = *pose;
    scan.has_box = s.stats.has_bbox;
    scan.bbox_scanner = s.stats.bbox_scanner;
    scan.fixed = std::find(fixed.begin(), fixed.end(), s.id) != fixed.end();
    site.push_back(std::move(scan));
  }
  return site;
}

bool BoxesOverlap(const SiteScan& a, const SiteScan& b, double margin) {
  if (!a.has_pose || !b.has_pose || !a.has_box || !b.has_box) return true;
  const auto box_a = WorldBoxOf(a.bbox_scanner, ToPose(a.world_from_scan));
  const auto box_b = WorldBoxOf(b.bbox_scanner, ToPose(b.world_from_scan));
  for (int r = 0; r < 3; ++r)
    if (box_a[3 + r] + margin < box_b[r] - margin || box_b[3 + r] + margin < box_a[r] - margin)
      return false;
  return true;
}

PoseEdit PairPoseEdit(std::uint32_t target, const RigidTransform& world_from_target,
                      std::uint32_t source, const PairRegistration& registration) {
  char text[160];
  std::snprintf(text, sizeof text, "register scan %u to scan %u (%s, rms %.1f mm)", source, target,
                registration.method.empty() ? "unnamed method" : registration.method.c_str(),
                1e3 * registration.residual_rms);
  return {text, {{source, ToPose(Compose(world_from_target, registration.target_from_source))}}};
}

namespace {

// Why a registration makes no link, or "" when it does.
std::string Refusal(const PairRegistration& r, const SiteOptions& options) {
  if (!r.converged) return "did not converge";
  if (r.overlap < options.min_overlap) {
    char text[96];
    std::snprintf(text, sizeof text, "overlap %.3f below the minimum %.3f", r.overlap,
                  options.min_overlap);
    return text;
  }
  return "";
}

std::string Joined(const std::vector<std::string>& warnings) {
  std::string text;
  for (const std::string& w : warnings)
    text += (text.empty() ? "" : "; ") + w;
  return text;
}

std::string Description(const SiteResult& result, std::size_t scans) {
  std::size_t rejected = 0;
  for (const auto& l : result.graph.links)
    rejected += l.rejected ? 1 : 0;
  double worst_deg = 0, worst_mm = 0;
  for (const auto& c : result.graph.cycles) {
    worst_deg = std::max(worst_deg, c.worst_rotation_deg_after);
    worst_mm = std::max(worst_mm, c.worst_translation_mm_after);
  }
  char text[256];
  std::snprintf(text, sizeof text,
                "register site: %zu scans, %zu links (%zu rejected), %zu cycles, worst link in a "
                "cycle %.4f deg %.2f mm after the pose graph",
                scans, result.graph.links.size(), rejected, result.graph.cycles.size(), worst_deg,
                worst_mm);
  return text;
}

}  // namespace

std::vector<SitePair> SitePairsOf(const std::vector<SiteScan>& scans, const SiteOptions& options) {
  std::vector<SitePair> pairs;
  for (std::size_t i = 0; i < scans.size(); ++i)
    for (std::size_t j = i + 1; j < scans.size(); ++j) {
      const SiteScan& target = scans[i];
      const SiteScan& source = scans[j];
      if (options.pairs == SitePairs::kOverlappingBoxes &&
          !BoxesOverlap(target, source, options.box_margin_m))
        continue;
      pairs.push_back({i, j,
                       target.has_pose && source.has_pose
                           ? Compose(Inverse(target.world_from_scan), source.world_from_scan)
                           : RigidTransform{}});
    }
  return pairs;
}

namespace {

bool Undetermined(const PoseGraphResult& graph, std::uint32_t scan) {
  const auto has = [scan](const std::vector<std::uint32_t>& v) {
    return std::find(v.begin(), v.end(), scan) != v.end();
  };
  return has(graph.disconnected) ||
         std::any_of(graph.undetermined.begin(), graph.undetermined.end(),
                     [&](const PoseGraphFreeMode& m) { return has(m.scans); });
}

// RegisterSite's second pass: the rejected and the free links registered again from the
// adjusted poses; whether any was replaced.
bool Reregister(const std::vector<SiteScan>& scans, const PairRegistrar& reregister,
                std::vector<PoseGraphLink>& links, SiteResult& result) {
  std::map<std::uint32_t, std::size_t> node;
  for (std::size_t i = 0; i < scans.size(); ++i)
    node[scans[i].scan] = i;
  bool replaced = false;
  for (std::size_t k = 0; k < links.size(); ++k) {
    const PoseGraphLinkReport& report = result.graph.links[k];
    if (!report.rejected && links[k].registration.free_directions.empty()) continue;
    if (Undetermined(result.graph, links[k].target) || Undetermined(result.graph, links[k].source))
      continue;  // the adjusted relative pose is arbitrary along the free direction
    const std::size_t t = node.at(links[k].target), s = node.at(links[k].source);
    const RigidTransform adjusted = Compose(Inverse(result.graph.nodes[t].world_from_scan),
                                            result.graph.nodes[s].world_from_scan);
    auto again = reregister(scans[t], scans[s], adjusted);
    if (!again.ok()) continue;
    SitePairReport& pair = result.pairs[result.link_pairs[k]];
    pair.registration = *again;
    pair.reregistered = true;
    links[k].registration = std::move(*again);
    replaced = true;
  }
  return replaced;
}

// Whether a link's pose came from a search over all poses rather than from the given ones.
bool FoundWithoutThePoses(const PairRegistration& r) {
  return r.method.starts_with("lines") || r.method.starts_with("fpfh");
}

// The scans cut off from every fixed scan when one unchecked, pose-free link is taken out
// (SiteResult::unconfirmed). A walk over the kept links per such link, O(scans + links) each;
// there are fewer such links than scans.
std::vector<std::uint32_t> Unconfirmed(const std::vector<PoseGraphNode>& nodes,
                                       const std::vector<PoseGraphLink>& links,
                                       const PoseGraphResult& graph) {
  std::map<std::uint32_t, std::size_t> index;
  for (std::size_t i = 0; i < nodes.size(); ++i)
    index[nodes[i].scan] = i;
  // Each node's kept links and the node at their other end, built once for every walk.
  std::vector<std::vector<std::pair<std::size_t, std::size_t>>> adjacent(nodes.size());
  for (std::size_t k = 0; k < links.size(); ++k) {
    if (graph.links[k].rejected) continue;
    const std::size_t t = index.at(links[k].target), u = index.at(links[k].source);
    adjacent[t].emplace_back(k, u);
    adjacent[u].emplace_back(k, t);
  }
  const auto reached = [&](std::optional<std::size_t> without) {
    std::vector<bool> seen(nodes.size(), false);
    std::vector<std::size_t> queue;
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (graph.nodes[i].fixed) seen[i] = true, queue.push_back(i);
    if (queue.empty()) seen[0] = true, queue.push_back(0);  // the first scan holds the frame
    while (!queue.empty()) {
      const std::size_t at = queue.back();
      queue.pop_back();
      for (const auto& [k, other] : adjacent[at])
        if (k != without && !seen[other]) seen[other] = true, queue.push_back(other);
    }
    return seen;
  };
  const std::vector<bool> all = reached(std::nullopt);
  std::set<std::uint32_t> cut;
  for (std::size_t k = 0; k < links.size(); ++k) {
    if (!graph.links[k].unchecked || graph.links[k].rejected) continue;
    if (!FoundWithoutThePoses(links[k].registration)) continue;
    const std::vector<bool> without = reached(k);
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (all[i] && !without[i]) cut.insert(nodes[i].scan);
  }
  return {cut.begin(), cut.end()};
}

}  // namespace

Result<SiteResult> RegisterSite(const std::vector<SiteScan>& scans,
                                const PairRegistrar& register_pair, const SiteOptions& options,
                                const PairRegistrar& reregister) {
  if (scans.size() < 2)
    return Status::InvalidArgument("a site registration needs two scans or more, got " +
                                   std::to_string(scans.size()));
  SiteResult result;
  std::vector<PoseGraphLink> links;
  for (const SitePair& tried : SitePairsOf(scans, options)) {
    const SiteScan& target = scans[tried.target];
    const SiteScan& source = scans[tried.source];
    SitePairReport pair{target.scan, source.scan, false, "", {}};
    auto registered = register_pair(target, source, tried.initial);
    if (!registered.ok()) {
      pair.reason = registered.status().message();
    } else {
      pair.registration = std::move(registered).value();
      pair.reason = Refusal(pair.registration, options);
      pair.linked = pair.reason.empty();
      if (pair.linked) {
        pair.reason = Joined(pair.registration.warnings);
        result.link_pairs.push_back(result.pairs.size());
        links.push_back({target.scan, source.scan, pair.registration});
      }
    }
    result.pairs.push_back(std::move(pair));
  }
  std::vector<PoseGraphNode> nodes;
  for (const SiteScan& s : scans)
    nodes.push_back({s.scan, s.world_from_scan, s.fixed});
  ASBUILT_ASSIGN_OR_RETURN(result.graph, AdjustPoseGraph(nodes, links, options.graph));
  if (reregister && Reregister(scans, reregister, links, result)) {
    ASBUILT_ASSIGN_OR_RETURN(result.graph, AdjustPoseGraph(nodes, links, options.graph));
  }
  result.unconfirmed = Unconfirmed(nodes, links, result.graph);
  std::vector<bool> held(nodes.size());
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    // A scan the links leave free along a direction keeps its pose: the adjusted one is right
    // in the other directions but arbitrary along that one (flagged by the caller).
    const bool undetermined = std::any_of(
        result.graph.undetermined.begin(), result.graph.undetermined.end(),
        [&](const PoseGraphFreeMode& m) {
          return std::find(m.scans.begin(), m.scans.end(), nodes[i].scan) != m.scans.end();
        });
    const bool unconfirmed =
        std::binary_search(result.unconfirmed.begin(), result.unconfirmed.end(), nodes[i].scan);
    const bool disconnected =
        undetermined || unconfirmed ||
        std::find(result.graph.disconnected.begin(), result.graph.disconnected.end(),
                  nodes[i].scan) != result.graph.disconnected.end();
    const bool fixed = result.graph.nodes[i].fixed ||
                       (i == 0 && std::none_of(scans.begin(), scans.end(),
                                               [](const SiteScan& s) { return s.fixed; }));
    if (!disconnected && !fixed)
      result.edit.poses.emplace_back(nodes[i].scan, ToPose(result.graph.nodes[i].world_from_scan));
  }
  result.edit.description = Description(result, scans.size());
  return result;
}

}  // namespace asbuilt
