#include "algorithms/registration/link_graph.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <deque>
#include <map>
#include <numeric>

namespace asbuilt {
namespace {

// Union-find over node indices, with one extra element standing for the fixed frame.
struct Sets {
  std::vector<std::size_t> up;
  explicit Sets(std::size_t n) : up(n) { std::iota(up.begin(), up.end(), 0); }
  std::size_t Find(std::size_t x) {
    while (up[x] != x)
      x = up[x] = up[up[x]];
    return x;
  }
  bool Join(std::size_t a, std::size_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return false;
    up[a] = b;
    return true;
  }
};

// The transform from node `to`'s frame ← node `from`'s frame along `link` (either direction).
RigidTransform Along(const GraphLink& link, std::size_t to) {
  return link.target == to ? link.target_from_source : Inverse(link.target_from_source);
}

std::size_t Other(const GraphLink& link, std::size_t node) {
  return link.target == node ? link.source : link.target;
}

// `relative` with the link's free directions taken out of δ = log(relative ∘ Z⁻¹), δ = (ω, τ)
// with relative = Exp(δ) ∘ Z (a point q = Z·p moves by ω × q + τ): Exp(δ') ∘ Z, δ' the part of δ
// orthogonal to the free directions (orthonormalised).
RigidTransform WithoutFree(const GraphLink& link, const RigidTransform& relative) {
  const Eigen::Matrix3d rz = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(
      link.target_from_source.rotation.data());
  const Eigen::Matrix3d rr =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(relative.rotation.data());
  const Eigen::AngleAxisd turn(rr * rz.transpose());
  const Eigen::Vector3d tz(link.target_from_source.translation.data());
  Eigen::Matrix<double, 6, 1> d;
  d << turn.angle() * turn.axis(), Eigen::Vector3d(relative.translation.data()) - turn * tz;
  std::vector<Eigen::Matrix<double, 6, 1>> basis;
  for (const auto& f : link.free) {
    Eigen::Matrix<double, 6, 1> v = Eigen::Map<const Eigen::Matrix<double, 6, 1>>(f.data());
    for (const auto& b : basis)
      v -= v.dot(b) * b;
    if (v.norm() < 1e-9) continue;
    basis.push_back(v.normalized());
    d -= d.dot(basis.back()) * basis.back();
  }
  const Eigen::Vector3d omega = d.head<3>();
  const Eigen::Matrix3d r =
      (omega.norm() > 0 ? Eigen::AngleAxisd(omega.norm(), omega.normalized()).toRotationMatrix()
                        : Eigen::Matrix3d::Identity());
  RigidTransform out;
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(out.rotation.data()) = r * rz;
  Eigen::Map<Eigen::Vector3d>(out.translation.data()) = r * tz + d.tail<3>();
  return out;
}

}  // namespace

LinkDiscrepancy Discrepancy(const GraphLink& link, const RigidTransform& world_from_target,
                            const RigidTransform& world_from_source) {
  RigidTransform relative = Compose(Inverse(world_from_target), world_from_source);
  if (!link.free.empty()) relative = WithoutFree(link, relative);
  return {RotationErrorDegrees(link.target_from_source, relative),
          TranslationError(link.target_from_source, relative)};
}

std::vector<TriangleVotes> VoteByTriangles(std::size_t nodes, const std::vector<GraphLink>& links,
                                           double rotation_tolerance_deg,
                                           double translation_tolerance_m) {
  std::vector<std::map<std::size_t, std::size_t>> adjacent(nodes);  // neighbour → first link
  for (std::size_t i = 0; i < links.size(); ++i) {
    adjacent[links[i].target].emplace(links[i].source, i);
    adjacent[links[i].source].emplace(links[i].target, i);
  }
  std::vector<TriangleVotes> votes(links.size());
  for (std::size_t i = 0; i < links.size(); ++i) {
    const std::size_t a = links[i].target, b = links[i].source;
    for (const auto& [c, ac] : adjacent[a]) {
      const auto bc = adjacent[b].find(c);
      if (c == b || bc == adjacent[b].end()) continue;
      // a ← b (this link) ∘ b ← c ∘ c ← a must be the identity.
      const RigidTransform loop = Compose(
          links[i].target_from_source, Compose(Along(links[bc->second], b), Along(links[ac], c)));
      const bool closes = RotationErrorDegrees(loop, RigidTransform{}) <= rotation_tolerance_deg &&
                          TranslationError(loop, RigidTransform{}) <= translation_tolerance_m;
      (closes ? votes[i].closed : votes[i].open) += 1;
    }
  }
  return votes;
}

SpanningTree GrowSpanningTree(const std::vector<RigidTransform>& poses,
                              const std::vector<bool>& fixed, const std::vector<GraphLink>& links,
                              const std::vector<std::size_t>& rank) {
  const std::size_t n = poses.size();
  SpanningTree tree;
  tree.in_tree.assign(links.size(), false);
  tree.up.assign(n, std::nullopt);
  tree.parent.assign(n, std::nullopt);
  tree.depth.assign(n, -1);
  tree.chained = poses;
  Sets sets(n + 1);  // element n: the fixed frame
  for (std::size_t i = 0; i < n; ++i)
    if (fixed[i]) sets.Join(i, n);
  std::vector<std::vector<std::size_t>> incident;
  incident.resize(n);
  for (const std::size_t i : rank)
    if (sets.Join(links[i].target, links[i].source)) {
      tree.in_tree[i] = true;
      incident[links[i].target].push_back(i);
      incident[links[i].source].push_back(i);
    }
  std::deque<std::size_t> queue;
  for (std::size_t i = 0; i < n; ++i)
    if (fixed[i]) {
      tree.depth[i] = 0;
      queue.push_back(i);
    }
  while (!queue.empty()) {
    const std::size_t node = queue.front();
    queue.pop_front();
    for (const std::size_t l : incident[node]) {
      const std::size_t next = Other(links[l], node);
      if (tree.depth[next] >= 0) continue;
      tree.depth[next] = tree.depth[node] + 1;
      tree.up[next] = l;
      tree.parent[next] = node;
      tree.chained[next] = Compose(tree.chained[node], Along(links[l], node));
      queue.push_back(next);
    }
  }
  return tree;
}

std::vector<GraphCycle> FundamentalCycles(const SpanningTree& tree,
                                          const std::vector<GraphLink>& links) {
  std::vector<GraphCycle> cycles;
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (tree.in_tree[i]) continue;
    std::size_t a = links[i].target, b = links[i].source;
    if (tree.depth[a] < 0 || tree.depth[b] < 0) continue;  // not reached from a fixed node
    // Climb from both ends to their meeting node (or to the fixed frame).
    std::vector<std::size_t> from_a{a}, from_b{b}, links_a, links_b;
    while (a != b && (tree.depth[a] > 0 || tree.depth[b] > 0)) {
      if (tree.depth[a] >= tree.depth[b]) {
        links_a.push_back(*tree.up[a]);
        a = *tree.parent[a];
        from_a.push_back(a);
      } else {
        links_b.push_back(*tree.up[b]);
        b = *tree.parent[b];
        from_b.push_back(b);
      }
    }
    GraphCycle cycle;
    cycle.through_fixed = a != b;
    // from_a, then from_b backwards without the meeting node (in from_a already).
    cycle.nodes = from_a;
    for (std::size_t k = from_b.size() - (cycle.through_fixed ? 0 : 1); k-- > 0;)
      cycle.nodes.push_back(from_b[k]);
    cycle.links = links_a;
    for (std::size_t k = links_b.size(); k-- > 0;)
      cycle.links.push_back(links_b[k]);
    cycle.links.push_back(i);
    cycles.push_back(std::move(cycle));
  }
  return cycles;
}

}  // namespace asbuilt
