#include "algorithms/registration/pose_graph.hpp"

#include <ceres/ceres.h>
#include <ceres/rotation.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <utility>

#include "algorithms/registration/link_graph.hpp"
#include "algorithms/registration/registration_information.hpp"

namespace asbuilt {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6, Eigen::RowMajor>;
using Vector6 = Eigen::Matrix<double, 6, 1>;

// e = (rotation vector, translation) of E = Z⁻¹ ∘ (X_a⁻¹ ∘ X_b), whitened by Lᵀ (Ω = L Lᵀ).
// Quaternions w x y z (Ceres' order and ToQuaternion's).
struct LinkCost {
  std::array<double, 4> z_conj;  // Z's rotation, conjugated
  Vec3 z_t;
  Matrix6 whiten;

  template <typename T>
  bool operator()(const T* qa, const T* ta, const T* qb, const T* tb, T* residual) const {
    const T qa_conj[4] = {qa[0], -qa[1], -qa[2], -qa[3]};
    T q_rel[4], t_rel[3];
    ceres::QuaternionProduct(qa_conj, qb, q_rel);
    const T d[3] = {tb[0] - ta[0], tb[1] - ta[1], tb[2] - ta[2]};
    ceres::UnitQuaternionRotatePoint(qa_conj, d, t_rel);
    const T qz[4] = {T(z_conj[0]), T(z_conj[1]), T(z_conj[2]), T(z_conj[3])};
    T q_err[4], e[6];
    ceres::QuaternionProduct(qz, q_rel, q_err);
    const T dt[3] = {t_rel[0] - z_t[0], t_rel[1] - z_t[1], t_rel[2] - z_t[2]};
    ceres::QuaternionToAngleAxis(q_err, e);
    ceres::UnitQuaternionRotatePoint(qz, dt, e + 3);
    for (int i = 0; i < 6; ++i) {
      residual[i] = T(0);
      for (int j = 0; j < 6; ++j)
        residual[i] += whiten(i, j) * e[j];
    }
    return true;
  }
};

// Lᵀ with Lᵀᵀ Lᵀ = Ω (from Ω's eigen-decomposition, so a rank-deficient Ω — a link that fixes
// only some directions — whitens only those); the identity-shaped Ω when it is all zero.
Matrix6 Whitening(const std::array<double, 36>& information, const RigidTransform& z,
                  const PoseGraphOptions& options) {
  const auto source_side = SourceSideInformation(information, z);
  Matrix6 omega = Eigen::Map<const Matrix6>(source_side.data());
  if (omega.isZero(0)) {
    Vector6 d;
    d << Eigen::Vector3d::Constant(1 / options.unweighted_sigma_rad),
        Eigen::Vector3d::Constant(1 / options.unweighted_sigma_m);
    return d.asDiagonal();
  }
  omega = 0.5 * (omega + omega.transpose()).eval();
  const Eigen::SelfAdjointEigenSolver<Matrix6> eigen(omega);
  const Vector6 roots = eigen.eigenvalues().cwiseMax(0).cwiseSqrt();
  return roots.asDiagonal() * eigen.eigenvectors().transpose();
}

double Chi2(const LinkCost& cost, const std::array<double, 4>& qa, const Vec3& ta,
            const std::array<double, 4>& qb, const Vec3& tb) {
  double r[6];
  cost(qa.data(), ta.data(), qb.data(), tb.data(), r);
  double sum = 0;
  for (const double v : r)
    sum += v * v;
  return sum;
}

struct NodeState {
  std::array<double, 4> q;
  Vec3 t;
};

NodeState StateOf(const RigidTransform& pose) {
  return {ToQuaternion(pose), pose.translation};
}

RigidTransform PoseOf(const NodeState& state) {
  const auto pose = FromQuaternion(state.q, state.t);
  return pose.ok() ? *pose : RigidTransform{};
}

Status Validate(const std::vector<PoseGraphNode>& nodes, const std::vector<PoseGraphLink>& links,
                std::map<std::uint32_t, std::size_t>& index) {
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    if (!index.emplace(nodes[i].scan, i).second)
      return Status::InvalidArgument("pose graph: scan " + std::to_string(nodes[i].scan) +
                                     " is listed twice");
    const auto& p = nodes[i].world_from_scan;
    if (!std::all_of(p.rotation.begin(), p.rotation.end(),
                     [](double v) { return std::isfinite(v); }) ||
        !std::all_of(p.translation.begin(), p.translation.end(),
                     [](double v) { return std::isfinite(v); }))
      return Status::InvalidArgument("pose graph: scan " + std::to_string(nodes[i].scan) +
                                     " has a non-finite pose");
  }
  for (const PoseGraphLink& l : links) {
    const std::string name =
        "pose graph: link " + std::to_string(l.target) + " <- " + std::to_string(l.source);
    if (!index.contains(l.target) || !index.contains(l.source))
      return Status::InvalidArgument(name + " names a scan that is no node");
    if (l.target == l.source) return Status::InvalidArgument(name + " joins a scan to itself");
    const auto& info = l.registration.information;
    const auto& z = l.registration.target_from_source;
    if (!std::all_of(info.begin(), info.end(), [](double v) { return std::isfinite(v); }) ||
        !std::all_of(z.translation.begin(), z.translation.end(),
                     [](double v) { return std::isfinite(v); }))
      return Status::InvalidArgument(name + " has a non-finite transform or information");
  }
  return Status::Ok();
}

// Whether the active links without `skip` still reach every node `reached` from a fixed node.
bool StaysConnected(const std::vector<GraphLink>& links, const std::vector<bool>& active,
                    std::size_t skip, const std::vector<bool>& fixed,
                    const std::vector<bool>& reached) {
  const std::size_t n = fixed.size();
  std::vector<std::size_t> up(n + 1);
  std::iota(up.begin(), up.end(), 0);
  auto find = [&](std::size_t x) {
    while (up[x] != x)
      x = up[x] = up[up[x]];
    return x;
  };
  for (std::size_t i = 0; i < n; ++i)
    if (fixed[i]) up[find(i)] = find(n);
  for (std::size_t l = 0; l < links.size(); ++l)
    if (active[l] && l != skip) up[find(links[l].target)] = find(links[l].source);
  for (std::size_t i = 0; i < n; ++i)
    if (reached[i] && find(i) != find(n)) return false;
  return true;
}

ceres::LossFunction* MakeLoss(const PoseGraphOptions& options) {
  switch (options.loss) {
    case RobustLoss::kHuber:
      return new ceres::HuberLoss(options.loss_scale);
    case RobustLoss::kCauchy:
      return new ceres::CauchyLoss(options.loss_scale);
    case RobustLoss::kNone:
      break;
  }
  return nullptr;
}

// One Ceres solve over the active links; the states are updated in place.
ceres::Solver::Summary Solve(std::vector<NodeState>& states, const std::vector<bool>& fixed,
                             const std::vector<GraphLink>& links,
                             const std::vector<LinkCost>& costs, const std::vector<bool>& active,
                             const PoseGraphOptions& options, bool robust) {
  ceres::Problem problem;
  std::vector<bool> added(states.size(), false);
  auto add = [&](std::size_t node) {
    if (added[node]) return;
    added[node] = true;
    problem.AddParameterBlock(states[node].q.data(), 4, new ceres::QuaternionManifold);
    problem.AddParameterBlock(states[node].t.data(), 3);
    if (fixed[node]) {
      problem.SetParameterBlockConstant(states[node].q.data());
      problem.SetParameterBlockConstant(states[node].t.data());
    }
  };
  for (std::size_t l = 0; l < links.size(); ++l) {
    if (!active[l]) continue;
    const std::size_t a = links[l].target, b = links[l].source;
    add(a);
    add(b);
    problem.AddResidualBlock(
        new ceres::AutoDiffCostFunction<LinkCost, 6, 4, 3, 4, 3>(new LinkCost(costs[l])),
        robust ? MakeLoss(options) : nullptr, states[a].q.data(), states[a].t.data(),
        states[b].q.data(), states[b].t.data());
  }
  ceres::Solver::Options solver;
  solver.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  solver.sparse_linear_algebra_library_type =
      ceres::IsSparseLinearAlgebraLibraryTypeAvailable(ceres::SUITE_SPARSE) ? ceres::SUITE_SPARSE
                                                                            : ceres::EIGEN_SPARSE;
  solver.max_num_iterations = options.max_iterations;
  solver.num_threads = 1;
  solver.logging_type = ceres::SILENT;
  solver.function_tolerance = 1e-12;
  solver.parameter_tolerance = 1e-12;
  ceres::Solver::Summary summary;
  ceres::Solve(solver, &problem, &summary);
  return summary;
}

// The directions no active link determines, at the adjusted states: JᵀJ of the whitened
// residuals over the reached nodes' tangents (rotation columns ÷ the scans' spread, so that a
// turn compares with a translation), fixed nodes' columns left out, its eigenvectors under
// `free_ratio` of the largest eigenvalue.
std::vector<PoseGraphFreeMode> FreeModes(
    std::vector<NodeState>& states, const std::vector<bool>& fixed,
    const std::vector<bool>& reached, const std::vector<GraphLink>& links,
    const std::vector<LinkCost>& costs, const std::vector<bool>& active,
    const std::vector<PoseGraphNode>& nodes, const PoseGraphOptions& options) {
  ceres::Problem problem;
  std::vector<double*> blocks;
  std::vector<int> column(states.size(), -1);  // first tangent column of a free node
  int columns = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  int count = 0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (!reached[i]) continue;
    problem.AddParameterBlock(states[i].q.data(), 4, new ceres::QuaternionManifold);
    problem.AddParameterBlock(states[i].t.data(), 3);
    blocks.push_back(states[i].q.data());
    blocks.push_back(states[i].t.data());
    mean += Eigen::Vector3d(states[i].t.data());
    ++count;
  }
  mean /= std::max(count, 1);
  double spread2 = 0;
  for (std::size_t i = 0; i < states.size(); ++i)
    if (reached[i]) spread2 += (Eigen::Vector3d(states[i].t.data()) - mean).squaredNorm();
  const double spread = std::max(1.0, std::sqrt(spread2 / std::max(count, 1)));
  for (std::size_t l = 0; l < links.size(); ++l)
    if (active[l])
      problem.AddResidualBlock(
          new ceres::AutoDiffCostFunction<LinkCost, 6, 4, 3, 4, 3>(new LinkCost(costs[l])), nullptr,
          states[links[l].target].q.data(), states[links[l].target].t.data(),
          states[links[l].source].q.data(), states[links[l].source].t.data());
  ceres::Problem::EvaluateOptions evaluate;
  evaluate.parameter_blocks = blocks;
  ceres::CRSMatrix crs;
  if (!problem.Evaluate(evaluate, nullptr, nullptr, nullptr, &crs)) return {};
  // Ceres' columns: 6 per reached node in `blocks` order; ours: 6 per reached node not fixed.
  std::vector<int> ours(crs.num_cols, -1);
  int reached_k = 0;
  for (std::size_t i = 0; i < states.size(); ++i) {
    if (!reached[i]) continue;
    if (!fixed[i]) {
      column[i] = columns;
      for (int c = 0; c < 6; ++c)
        ours[6 * reached_k + c] = columns + c;
      columns += 6;
    }
    ++reached_k;
  }
  if (columns == 0) return {};
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, columns);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k)
      if (const int c = ours[crs.cols[k]]; c >= 0)
        j(r, c) = crs.values[k] / (c % 6 < 3 ? spread : 1.0);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(j.transpose() * j);
  const double cut = options.free_ratio * std::max(eigen.eigenvalues().maxCoeff(), 1e-300);
  std::vector<PoseGraphFreeMode> modes;
  for (int e = 0; e < columns; ++e) {
    if (eigen.eigenvalues()(e) > cut) continue;
    const Eigen::VectorXd v = eigen.eigenvectors().col(e);
    PoseGraphFreeMode mode;
    double most = 0;
    for (std::size_t i = 0; i < states.size(); ++i) {
      if (column[i] < 0) continue;
      const Eigen::Matrix<double, 6, 1> part = v.segment<6>(column[i]);
      if (part.norm() > options.free_share) mode.scans.push_back(nodes[i].scan);
      if (part.norm() <= most) continue;
      most = part.norm();
      mode.turn = part.head<3>().norm() > part.tail<3>().norm();
      Eigen::Vector3d d = (mode.turn ? part.head<3>() : part.tail<3>()).normalized();
      Eigen::Index largest = 0;
      d.cwiseAbs().maxCoeff(&largest);
      if (d(largest) < 0) d = -d;  // an eigenvector's sign is arbitrary
      mode.direction = {d.x(), d.y(), d.z()};
    }
    if (mode.scans.empty()) continue;
    // A free space of several dimensions (each scan of a row free along it on its own, a pair
    // that shares only the ground free in x, y and a yaw) comes as any basis of it: the modes of
    // one kind (translations, turns) are said once, their scans joined, their count kept.
    const auto same = std::find_if(modes.begin(), modes.end(),
                                   [&](const PoseGraphFreeMode& m) { return m.turn == mode.turn; });
    if (same == modes.end()) {
      modes.push_back(std::move(mode));
      continue;
    }
    ++same->dimensions;
    for (const std::uint32_t scan : mode.scans)
      if (std::find(same->scans.begin(), same->scans.end(), scan) == same->scans.end())
        same->scans.push_back(scan);
    std::sort(same->scans.begin(), same->scans.end());
  }
  return modes;
}

}  // namespace

Result<PoseGraphResult> AdjustPoseGraph(const std::vector<PoseGraphNode>& nodes,
                                        const std::vector<PoseGraphLink>& links,
                                        const PoseGraphOptions& options) {
  std::map<std::uint32_t, std::size_t> index;
  ASBUILT_RETURN_IF_ERROR(Validate(nodes, links, index));
  const std::size_t n = nodes.size();
  std::vector<RigidTransform> given(n);
  std::vector<bool> fixed(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    given[i] = nodes[i].world_from_scan;
    fixed[i] = nodes[i].fixed;
  }
  if (n > 0 && std::none_of(fixed.begin(), fixed.end(), [](bool f) { return f; })) fixed[0] = true;

  std::vector<GraphLink> graph;
  std::vector<LinkCost> costs;
  for (const PoseGraphLink& l : links) {
    const auto& info = l.registration.information;
    double weight = 0;
    for (int i = 0; i < 6; ++i)
      weight += info[7 * i];
    graph.push_back({index.at(l.target), index.at(l.source), l.registration.target_from_source,
                     weight, l.registration.free_directions});
    const auto q = ToQuaternion(l.registration.target_from_source);
    costs.push_back({{q[0], -q[1], -q[2], -q[3]},
                     l.registration.target_from_source.translation,
                     Whitening(info, l.registration.target_from_source, options)});
  }

  // (1) Votes, the tree of the most consistent links, the chained poses, the cycles.
  const auto votes =
      VoteByTriangles(n, graph, options.triangle_rotation_deg, options.triangle_translation_m);
  std::vector<std::size_t> rank(graph.size());
  std::iota(rank.begin(), rank.end(), 0);
  std::stable_sort(rank.begin(), rank.end(), [&](std::size_t a, std::size_t b) {
    const int sa = votes[a].closed - votes[a].open, sb = votes[b].closed - votes[b].open;
    return sa != sb ? sa > sb : graph[a].weight > graph[b].weight;
  });
  const SpanningTree tree = GrowSpanningTree(given, fixed, graph, rank);
  const std::vector<GraphCycle> cycles = FundamentalCycles(tree, graph);

  PoseGraphResult result;
  std::vector<bool> reached(n);
  for (std::size_t i = 0; i < n; ++i) {
    reached[i] = tree.depth[i] >= 0;
    if (!reached[i]) result.disconnected.push_back(nodes[i].scan);
  }
  std::vector<NodeState> states(n);
  for (std::size_t i = 0; i < n; ++i)
    states[i] = StateOf(options.start_from_given || !reached[i] ? given[i] : tree.chained[i]);

  // (2) The robust solve, which a bad link cannot drag far; (3) plain least squares from there,
  // the worst link above the χ² bound that is no bridge rejected and the rest solved again, until
  // none is (the χ² test is of the maximum-likelihood fit, which the robust loss would bias by
  // down-weighting good links with larger residuals).
  // Links among scans no fixed scan reaches stay out: their poses would float free (no gauge).
  std::vector<bool> active(graph.size());
  for (std::size_t l = 0; l < graph.size(); ++l)
    active[l] = reached[graph[l].target] && reached[graph[l].source];
  result.links.resize(graph.size());
  std::vector<double> chi2(graph.size(), 0);
  // Nothing to adjust: the poses stand as given.
  result.converged = std::none_of(active.begin(), active.end(), [](bool a) { return a; });
  bool robust = options.loss != RobustLoss::kNone;
  for (std::size_t round = 0; round <= graph.size() + 1; ++round) {
    if (std::none_of(active.begin(), active.end(), [](bool a) { return a; })) break;
    const auto summary = Solve(states, fixed, graph, costs, active, options, robust);
    ++result.solves;
    result.iterations += static_cast<int>(summary.iterations.size());
    if (round == 0) result.initial_cost = summary.initial_cost;
    result.final_cost = summary.final_cost;
    result.converged = summary.termination_type == ceres::CONVERGENCE;
    result.solver_summary = summary.BriefReport();
    if (std::exchange(robust, false)) continue;
    std::optional<std::size_t> worst;
    for (std::size_t l = 0; l < graph.size(); ++l) {
      const auto& a = states[graph[l].target];
      const auto& b = states[graph[l].source];
      chi2[l] = Chi2(costs[l], a.q, a.t, b.q, b.t);
      if (!active[l] || chi2[l] <= options.reject_chi2) continue;
      if (!StaysConnected(graph, active, l, fixed, reached)) {
        result.links[l].unchecked = true;
        continue;
      }
      if (!worst || chi2[l] > chi2[*worst]) worst = l;
    }
    if (!worst) break;
    active[*worst] = false;
    result.links[*worst].rejected = true;
  }

  if (std::any_of(graph.begin(), graph.end(), [](const GraphLink& g) { return !g.free.empty(); }))
    result.undetermined = FreeModes(states, fixed, reached, graph, costs, active, nodes, options);

  // Reports.
  result.nodes = nodes;
  for (std::size_t i = 0; i < n; ++i)
    if (reached[i]) result.nodes[i].world_from_scan = PoseOf(states[i]);
  std::vector<LinkDiscrepancy> after(graph.size());
  for (std::size_t l = 0; l < graph.size(); ++l) {
    PoseGraphLinkReport& r = result.links[l];
    const std::size_t a = graph[l].target, b = graph[l].source;
    r.target = links[l].target;
    r.source = links[l].source;
    const auto before = Discrepancy(graph[l], given[a], given[b]);
    after[l] =
        Discrepancy(graph[l], result.nodes[a].world_from_scan, result.nodes[b].world_from_scan);
    r.rotation_deg_before = before.rotation_deg;
    r.translation_mm_before = 1e3 * before.translation_m;
    r.rotation_deg_after = after[l].rotation_deg;
    r.translation_mm_after = 1e3 * after[l].translation_m;
    r.chi2_after = chi2[l];
    r.triangles_closed = votes[l].closed;
    r.triangles_open = votes[l].open;
    const bool in_cycle = std::any_of(cycles.begin(), cycles.end(), [&](const GraphCycle& c) {
      return std::find(c.links.begin(), c.links.end(), l) != c.links.end();
    });
    if (!in_cycle) r.unchecked = true;
    if (!reached[a] || !reached[b]) {
      r.note = "joins scans not connected to a fixed scan: not adjusted";
    } else if (r.rejected) {
      r.note = "rejected: chi2 " + std::to_string(chi2[l]) + " over " +
               std::to_string(options.reject_chi2) + " after the adjustment (" +
               std::to_string(votes[l].open) + " of " +
               std::to_string(votes[l].open + votes[l].closed) + " triangles open)";
    } else if (chi2[l] > options.reject_chi2) {
      r.note = "doubtful: chi2 " + std::to_string(chi2[l]) + " over " +
               std::to_string(options.reject_chi2) +
               ", but no other link joins these scans to check it";
    } else if (!in_cycle) {
      r.note = "unchecked: in no cycle";
    }
  }
  for (const GraphCycle& c : cycles) {
    PoseGraphCycleReport r;
    for (const std::size_t node : c.nodes)
      r.scans.push_back(nodes[node].scan);
    r.links = c.links;
    r.through_fixed = c.through_fixed;
    const GraphLink& closing = graph[c.links.back()];
    const auto closure =
        Discrepancy(closing, tree.chained[closing.target], tree.chained[closing.source]);
    r.closure_rotation_deg = closure.rotation_deg;
    r.closure_translation_mm = 1e3 * closure.translation_m;
    for (const std::size_t l : c.links) {
      r.has_rejected_link = r.has_rejected_link || result.links[l].rejected;
      r.has_free_link = r.has_free_link || !graph[l].free.empty();
      r.worst_rotation_deg_after = std::max(r.worst_rotation_deg_after, after[l].rotation_deg);
      r.worst_translation_mm_after =
          std::max(r.worst_translation_mm_after, 1e3 * after[l].translation_m);
    }
    result.cycles.push_back(std::move(r));
  }
  return result;
}

}  // namespace asbuilt
