#include "algorithms/model/construct/branch_search.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>

#include "algorithms/model/construct/flange_search.hpp"
#include "algorithms/primitive_fit.hpp"
#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

constexpr double kDegree = std::numbers::pi / 180;
constexpr double kAlongBin = 0.1;  // metres along the run
constexpr int kAngleBins = 36;     // about it (10° each)
constexpr std::size_t kMaxFitPoints = 2000;

// A point outside the run: its position along the run's axis and its offset across it.
struct Outside {
  double t;
  V radial;
};

// The fitted cylinder as a branch of the run, or nullopt where it is not one.
std::optional<Branch> AsBranch(const BranchSearch& search, const V& o, const V& d,
                               const FitResult& fit, std::span<const V> candidates) {
  if (fit.rms > search.max_rms) return std::nullopt;
  const Primitive& cylinder = fit.primitive;
  V axis = E(cylinder.axis_dir).normalized();
  const V point = E(cylinder.axis_point);
  if (std::abs(axis.dot(d)) > std::sin(5 * kDegree)) return std::nullopt;
  if (cylinder.radius > search.run_radius + 0.003 || cylinder.radius < 0.01) return std::nullopt;
  // Where the axes pass closest (not parallel: checked above).
  const V w = o - point;
  const double b = d.dot(axis), denominator = 1 - b * b;
  const double s = (b * axis.dot(w) - d.dot(w)) / denominator;
  const double t = (axis.dot(w) - b * d.dot(w)) / denominator;
  const V on_run = o + s * d, meet = point + t * axis;
  if ((on_run - meet).norm() > search.axis_tolerance || s < 0 || s > search.length)
    return std::nullopt;
  std::vector<double> along, angles;
  const V u = (d - axis * axis.dot(d)).normalized();
  const V v = axis.cross(u);
  for (const V& p : candidates) {
    const V r = p - on_run;
    const double h = r.dot(axis);
    const V radial = r - h * axis;
    if (std::abs(radial.norm() - cylinder.radius) > search.tolerance) continue;
    along.push_back(h);
    angles.push_back(std::atan2(radial.dot(v), radial.dot(u)));
  }
  if (along.size() < search.min_points) return std::nullopt;
  // Away from the run: the points' side of it.
  std::sort(along.begin(), along.end());
  if (along[along.size() / 2] < 0) {
    axis = -axis;
    for (double& h : along)
      h = -h;
    std::sort(along.begin(), along.end());
  }
  Branch branch;
  branch.at = s;
  branch.direction = A(axis);
  branch.diameter = 2 * cylinder.radius;
  branch.from = along.front();
  branch.to = along.back();
  branch.points = along.size();
  branch.coverage = AngularCoverage(angles);
  if (branch.coverage < search.min_coverage || branch.to - branch.from < search.min_length)
    return std::nullopt;
  return branch;
}

// The hypothesis "a branch leaves the run at `foot` along `u`": its points (out from the run, near
// that line; into `candidates`) fitted from it, or nullopt when too few or the fit fails.
std::optional<FitResult> FitHypothesis(const BranchSearch& search, std::span<const Vec3> points,
                                       const V& foot, const V& u, std::vector<V>& candidates) {
  for (const Vec3& p : points) {
    const V r = E(p) - foot;
    const double h = r.dot(u);
    if (h < search.inner_radius || h > search.max_length) continue;
    if ((r - h * u).norm() <= search.run_radius + 2 * search.tolerance) candidates.push_back(E(p));
  }
  if (candidates.size() < search.min_points) return std::nullopt;
  // An even subsample is enough to place the axis (all the points are counted after).
  std::vector<Vec3> fit_points;
  const std::size_t stride = candidates.size() / kMaxFitPoints + 1;
  for (std::size_t i = 0; i < candidates.size(); i += stride)
    fit_points.push_back(A(candidates[i]));
  FitOptions options;
  Primitive start;
  start.type = PrimitiveType::kCylinder;
  start.axis_point = A(foot);
  start.axis_dir = A(u);
  start.radius = search.run_radius;
  options.start = start;
  if (search.fixed_radius) options.fixed_radius = search.run_radius;
  auto fit = FitPrimitive(PrimitiveType::kCylinder, fit_points, {}, options);
  if (!fit.ok()) return std::nullopt;
  return *fit;
}

}  // namespace

std::vector<Branch> FindBranches(const BranchSearch& search, std::span<const Vec3> points) {
  const V o = E(search.origin), d = E(search.axis).normalized();
  const V e1 = d.unitOrthogonal(), e2 = d.cross(e1);
  std::vector<Outside> outside;
  std::map<std::pair<int, int>, std::vector<std::size_t>> bins;
  for (const Vec3& p : points) {
    const V r = E(p) - o;
    const double t = r.dot(d);
    if (t < 0 || t > search.length) continue;
    const V radial = r - t * d;
    const double rho = radial.norm();
    if (rho < search.inner_radius || rho > search.reach) continue;
    const double angle = std::atan2(radial.dot(e2), radial.dot(e1)) + std::numbers::pi;
    const int a =
        std::min(kAngleBins - 1, static_cast<int>(angle / (2 * std::numbers::pi) * kAngleBins));
    bins[{static_cast<int>(t / kAlongBin), a}].push_back(outside.size());
    outside.push_back({t, radial});
  }
  auto count_at = [&](int along, int angle) -> std::size_t {
    const auto it = bins.find({along, angle});
    return it == bins.end() ? 0 : it->second.size();
  };
  std::vector<std::pair<std::size_t, std::pair<int, int>>> seeds;
  for (const auto& [bin, members] : bins)
    if (members.size() >= std::max<std::size_t>(1, search.min_points / 4) &&
        members.size() >=
            2 * std::max(count_at(bin.first - 3, bin.second), count_at(bin.first + 3, bin.second)))
      seeds.push_back({members.size(), bin});
  std::sort(seeds.begin(), seeds.end(), std::greater<>());
  std::vector<Branch> found;
  std::vector<std::pair<double, V>> tried;  // hypotheses: position along the run, direction
  int hypotheses = 0;
  for (const auto& [count, bin] : seeds) {
    if (hypotheses >= search.max_hypotheses) break;
    // The seed and its neighbours give the hypothesis: where along the run, which way out.
    double t_sum = 0;
    V direction = V::Zero();
    std::size_t n = 0;
    for (int dt = -1; dt <= 1; ++dt)
      for (int da = -1; da <= 1; ++da) {
        const auto it = bins.find({bin.first + dt, (bin.second + da + kAngleBins) % kAngleBins});
        if (it == bins.end()) continue;
        for (std::size_t i : it->second) {
          t_sum += outside[i].t;
          direction += outside[i].radial.normalized();
          ++n;
        }
      }
    const double t0 = t_sum / double(n);
    const V u = direction.normalized();
    const bool seen = std::any_of(tried.begin(), tried.end(), [&](const auto& h) {
      return std::abs(h.first - t0) < search.run_radius + kAlongBin &&
             h.second.dot(u) > std::cos(30 * kDegree);
    });
    if (seen) continue;
    tried.push_back({t0, u});
    ++hypotheses;
    const V foot = o + t0 * d;
    std::vector<V> candidates;
    const auto fit = FitHypothesis(search, points, foot, u, candidates);
    if (!fit) continue;
    auto branch = AsBranch(search, o, d, *fit, candidates);
    if (!branch) continue;
    const V bd = E(branch->direction);
    tried.back() = {branch->at, bd};
    const bool duplicate = std::any_of(found.begin(), found.end(), [&](const Branch& b) {
      return std::abs(b.at - branch->at) < search.run_radius && E(b.direction).dot(bd) > 0.9;
    });
    if (!duplicate) found.push_back(*branch);
  }
  std::sort(found.begin(), found.end(),
            [](const Branch& a, const Branch& b) { return a.at < b.at; });
  return found;
}

}  // namespace asbuilt
