#include "algorithms/registration/icp.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <unordered_set>
#include <vector>

namespace asbuilt {
namespace {

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// One sample's correspondence in the current pose: the sample moved into the target frame, the
// target normal it is measured along and the signed point-to-plane residual.
struct Match {
  Eigen::Vector3d x, m;
  double r = 0;
};

Eigen::Matrix3d RotationOf(const RigidTransform& t) {
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(t.rotation.data());
}

RigidTransform FromEigen(const Eigen::Matrix3d& r, const Eigen::Vector3d& t) {
  RigidTransform out;
  Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(out.rotation.data()) = r;
  out.translation = {t.x(), t.y(), t.z()};
  return out;
}

// The correspondences of every sample at `pose` within `max_distance` and the normal angle.
std::vector<Match> FindMatches(const ScanCloud& source, const ScanCloud& target,
                               const PointKdTree& tree, const RigidTransform& pose,
                               double max_distance, double point_gap, double min_cos) {
  const Eigen::Matrix3d rotation = RotationOf(pose);
  const Eigen::Vector3d t(pose.translation.data());
  std::vector<Match> all(source.points.size());
  std::vector<char> found(source.points.size(), 0);
  oneapi::tbb::parallel_for(
      oneapi::tbb::blocked_range<std::size_t>(0, source.points.size(), 2048),
      [&](const oneapi::tbb::blocked_range<std::size_t>& range) {
        for (std::size_t i = range.begin(); i < range.end(); ++i) {
          const Eigen::Vector3d x =
              rotation * Eigen::Vector3f(source.points[i].data()).cast<double>() + t;
          const Vec3f query{static_cast<float>(x.x()), static_cast<float>(x.y()),
                            static_cast<float>(x.z())};
          std::uint32_t j = 0;
          float d2 = 0;
          if (!tree.Nearest(query, static_cast<float>(max_distance + point_gap), j, d2)) continue;
          const Eigen::Vector3d m = Eigen::Vector3f(target.normals[j].data()).cast<double>();
          const Eigen::Vector3d n =
              rotation * Eigen::Vector3f(source.normals[i].data()).cast<double>();
          if (n.dot(m) < min_cos) continue;
          const Eigen::Vector3d q = Eigen::Vector3f(target.points[j].data()).cast<double>();
          const double residual = (x - q).dot(m);
          if (std::abs(residual) > max_distance) continue;
          all[i] = Match{x, m, residual};
          found[i] = 1;
        }
      });
  std::vector<Match> matches;
  matches.reserve(source.points.size());
  for (std::size_t i = 0; i < all.size(); ++i)
    if (found[i]) matches.push_back(all[i]);
  return matches;
}

// The weighted normal equations of one step, in the well-conditioned parameters (L·ω, t_c) of a
// rotation about the matches' centroid c scaled by their spread L, and in the plain (ω, t).
struct NormalEquations {
  Mat6 scaled = Mat6::Zero(), plain = Mat6::Zero();
  Vec6 rhs = Vec6::Zero();  // of the scaled system
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  double spread = 1, weight = 0, weighted_r2 = 0;
  std::uint64_t kept = 0;
  double kept_r2 = 0;
};

NormalEquations Accumulate(const std::vector<Match>& matches, RobustEstimator estimator,
                           double scale) {
  NormalEquations e;
  std::vector<double> w(matches.size());
  for (std::size_t i = 0; i < matches.size(); ++i) {
    w[i] = RobustWeight(estimator, matches[i].r, scale);
    e.centroid += w[i] * matches[i].x;
    e.weight += w[i];
  }
  if (e.weight <= 0) return e;
  e.centroid /= e.weight;
  double spread2 = 0;
  for (std::size_t i = 0; i < matches.size(); ++i)
    spread2 += w[i] * (matches[i].x - e.centroid).squaredNorm();
  e.spread = std::max(std::sqrt(spread2 / e.weight), 1e-6);
  for (std::size_t i = 0; i < matches.size(); ++i) {
    if (w[i] <= 0) continue;
    const Match& k = matches[i];
    Vec6 j, js;
    j << k.x.cross(k.m), k.m;
    js << (k.x - e.centroid).cross(k.m) / e.spread, k.m;
    e.plain.noalias() += w[i] * j * j.transpose();
    e.scaled.noalias() += w[i] * js * js.transpose();
    e.rhs.noalias() -= w[i] * k.r * js;
    e.weighted_r2 += w[i] * k.r * k.r;
    ++e.kept;
    e.kept_r2 += k.r * k.r;
  }
  return e;
}

// The step (ω, t) in the target frame; directions whose eigenvalue is below `ratio` of the
// largest are left out (they are not constrained: a plane or a corridor slides along them).
Vec6 SolveStep(const NormalEquations& e, double ratio) {
  const Eigen::SelfAdjointEigenSolver<Mat6> solver(e.scaled);
  const Vec6 lambda = solver.eigenvalues();
  const double cut = ratio * lambda(5);
  Vec6 u = Vec6::Zero();
  for (int k = 0; k < 6; ++k)
    if (lambda(k) > cut && lambda(k) > 0) {
      const Vec6 v = solver.eigenvectors().col(k);
      u += v * (v.dot(e.rhs) / lambda(k));
    }
  const Eigen::Vector3d omega = u.head<3>() / e.spread;
  const Eigen::Vector3d t = u.tail<3>() - omega.cross(e.centroid);  // x + ω×(x − c) + t_c
  Vec6 step;
  step << omega, t;
  return step;
}

RigidTransform ApplyStep(const RigidTransform& pose, const Vec6& step) {
  const Eigen::Vector3d omega = step.head<3>();
  const double angle = omega.norm();
  const Eigen::Matrix3d dr = angle > 0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix()
                                       : Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d r = dr * RotationOf(pose);
  const Eigen::Vector3d t = dr * Eigen::Vector3d(pose.translation.data()) + step.tail<3>();
  // Re-orthonormalise so that many small steps do not drift off the rotations.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(r, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return FromEigen(svd.matrixU() * svd.matrixV().transpose(), t);
}

double RobustScale(const std::vector<Match>& matches, double floor) {
  std::vector<double> r(matches.size());
  for (std::size_t i = 0; i < matches.size(); ++i)
    r[i] = matches[i].r;
  return std::max(ResidualScale(r), floor);
}

std::string Format(const char* format, double a, double b = 0) {
  char text[256];
  std::snprintf(text, sizeof text, format, a, b);
  return text;
}

// The least constrained direction in words: a translation or a turn, and which way.
std::string WeakDirection(const NormalEquations& e) {
  const Eigen::SelfAdjointEigenSolver<Mat6> solver(e.scaled);
  const Vec6 v = solver.eigenvectors().col(0);
  const bool turn = v.head<3>().norm() > v.tail<3>().norm();
  Eigen::Vector3d d = (turn ? v.head<3>() : v.tail<3>()).normalized();
  Eigen::Index largest = 0;
  d.cwiseAbs().maxCoeff(&largest);
  if (d(largest) < 0) d = -d;  // an eigenvector's sign is arbitrary: say it one way
  for (int k = 0; k < 3; ++k)
    if (std::abs(d(k)) < 0.005) d(k) = 0;  // no "-0.00"
  char text[160];
  std::snprintf(text, sizeof text, "%s (%.2f, %.2f, %.2f)",
                turn ? "a turn about the axis" : "a translation along", d.x(), d.y(), d.z());
  return text;
}

// The information Σ w JᵀJ / σ² over the plain (ω, t) without the directions SolveStep leaves
// out (eigenvalue of the scaled system under `ratio` of the largest): along them the pose is the
// start's, never measured, so the link must say nothing there. The scaled parameters are
// u = A·δ (u_ω = L·ω, u_t = t + ω × c), plain = Aᵀ·scaled·A; a free direction v of the scaled
// system is δ = A⁻¹·v, stored normalised.
void DeterminedInformation(const NormalEquations& e, double ratio, double sigma,
                           PairRegistration& out) {
  const Eigen::SelfAdjointEigenSolver<Mat6> solver(e.scaled);
  Mat6 a = Mat6::Zero();
  a.topLeftCorner<3, 3>() = e.spread * Eigen::Matrix3d::Identity();
  a.bottomRightCorner<3, 3>() = Eigen::Matrix3d::Identity();
  // ω × c = −[c]ₓ ω.
  a.bottomLeftCorner<3, 3>() << 0, e.centroid.z(), -e.centroid.y(), -e.centroid.z(), 0,
      e.centroid.x(), e.centroid.y(), -e.centroid.x(), 0;
  Mat6 kept = e.scaled;
  const double cut = ratio * solver.eigenvalues()(5);
  for (int k = 0; k < 6; ++k) {
    if (solver.eigenvalues()(k) > cut && solver.eigenvalues()(k) > 0) continue;
    const Vec6 v = solver.eigenvectors().col(k);
    kept -= solver.eigenvalues()(k) * v * v.transpose();
    const Vec6 d = a.fullPivLu().solve(v).normalized();
    out.free_directions.push_back({d(0), d(1), d(2), d(3), d(4), d(5)});
  }
  const Mat6 plain = a.transpose() * kept * a / (sigma * sigma);
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(out.information.data()) =
      0.5 * (plain + plain.transpose());
}

// The correspondences that count as independent: the occupied cells of edge `cell` (target
// frame) among the matches that kept a weight; all kept matches where `cell` is 0.
std::uint64_t IndependentSamples(const std::vector<Match>& matches, RobustEstimator estimator,
                                 double scale, double cell) {
  std::unordered_set<std::uint64_t> cells;
  std::uint64_t kept = 0;
  for (const Match& k : matches) {
    if (RobustWeight(estimator, k.r, scale) <= 0) continue;
    ++kept;
    if (cell <= 0) continue;
    std::uint64_t key = 0;
    for (int a = 0; a < 3; ++a)  // 21 bits an axis: ±1 M cells
      key = (key << 21) | (static_cast<std::uint64_t>(
                               static_cast<std::int64_t>(std::floor(k.x(a) / cell)) + (1 << 20)) &
                           ((1u << 21) - 1));
    cells.insert(key);
  }
  return cell > 0 ? cells.size() : kept;
}

// RMS, correspondences, overlap, information and warnings at the final pose.
void Summarise(const NormalEquations& e, std::uint64_t independent, std::size_t matched,
               std::size_t samples, const IcpOptions& options, PairRegistration& out) {
  out.correspondences = e.kept;
  out.residual_rms = e.kept > 0 ? std::sqrt(e.kept_r2 / static_cast<double>(e.kept)) : 0;
  out.overlap = samples > 0 ? static_cast<double>(matched) / static_cast<double>(samples) : 0;
  const double sigma =
      std::max(std::sqrt(e.weighted_r2 / std::max(e.weight, 1e-300)), options.min_scale);
  // Σ w JᵀJ / σ² treats every correspondence as independent; their errors are not (IcpOptions::
  // information_cell): the information of `independent` samples, as many as the cells they fill.
  const double independent_share =
      std::min(1.0, static_cast<double>(independent) /
                        static_cast<double>(std::max<std::uint64_t>(e.kept, 1)));
  DeterminedInformation(e, options.degenerate_ratio, sigma / std::sqrt(independent_share), out);
  if (out.overlap < options.low_overlap)
    out.warnings.push_back(
        Format("low overlap: %.1f %% of the source's samples have a "
               "correspondence (below %.0f %%)",
               100 * out.overlap, 100 * options.low_overlap));
  const Eigen::SelfAdjointEigenSolver<Mat6> solver(e.scaled);
  const double ratio = solver.eigenvalues()(0) / std::max(solver.eigenvalues()(5), 1e-300);
  // The noise's share of the error along it, σ/√λ in the scaled (metre) parameters: said, not
  // judged by (IcpOptions: the systematic pull of the other surfaces dominates).
  const double noise_mm = 1e3 * sigma / std::sqrt(std::max(solver.eigenvalues()(0), 1e-300));
  if (ratio < options.degenerate_ratio)
    out.warnings.push_back(Format("degenerate: the geometry hardly constrains one direction (its "
                                  "eigenvalue is %.1e of the largest, below %.0e): ",
                                  ratio, options.degenerate_ratio) +
                           WeakDirection(e) + " is not determined" +
                           Format(" (noise alone: %.2g mm along it; the other surfaces' pull, up "
                                  "to 4e-6 m over the ratio on the simulated monument: %.2g mm)",
                                  noise_mm, 4e-3 / std::max(ratio, 1e-12)));
}

// One stage at one correspondence distance: steps until one is below the convergence sizes, the
// stage's iterations run out or the correspondences do (`starved`).
struct Stage {
  int iterations = 0;
  bool converged = false, starved = false;
  Vec6 last_step = Vec6::Zero();
};

Stage RunStage(const ScanCloud& source, const ScanCloud& target, const PointKdTree& tree,
               double distance, bool last_stage, double min_cos, const IcpOptions& options,
               RigidTransform& pose) {
  Stage stage;
  // Before the last stage, the scale reaches the stage's distance (IcpOptions).
  const double scale_floor =
      last_stage ? options.min_scale
                 : std::max(options.min_scale, options.scale_floor_per_distance * distance);
  for (int k = 0; k < options.max_iterations; ++k) {
    const std::vector<Match> matches =
        FindMatches(source, target, tree, pose, distance, options.max_point_gap, min_cos);
    if (matches.size() < options.min_correspondences) {
      stage.starved = true;
      break;
    }
    const NormalEquations e =
        Accumulate(matches, options.estimator, RobustScale(matches, scale_floor));
    if (e.kept < options.min_correspondences) break;
    stage.last_step = SolveStep(e, options.degenerate_ratio);
    pose = ApplyStep(pose, stage.last_step);
    ++stage.iterations;
    if (stage.last_step.head<3>().norm() * 180 / std::numbers::pi <
            options.converged_rotation_degrees &&
        stage.last_step.tail<3>().norm() < options.converged_translation) {
      stage.converged = true;
      break;
    }
  }
  return stage;
}

}  // namespace

PairRegistration RegisterPointToPlane(const ScanCloud& source, const ScanCloud& target,
                                      const RigidTransform& initial, const IcpOptions& options) {
  PairRegistration out;
  out.method = "icp";
  out.target_from_source = initial;
  const PointKdTree tree(target.points);
  const double min_cos = std::cos(options.max_normal_angle_degrees * std::numbers::pi / 180);
  RigidTransform pose = initial;
  double distance = options.max_distance_start;
  Stage stage;
  bool last_stage = false;
  while (!last_stage) {
    if (distance <= options.max_distance_end * (1 + 1e-9)) {
      distance = options.max_distance_end;
      last_stage = true;
    }
    stage = RunStage(source, target, tree, distance, last_stage, min_cos, options, pose);
    out.iterations += stage.iterations;
    if (stage.starved) break;
    if (!last_stage) distance *= options.stage_factor;
  }
  const Vec6& last_step = stage.last_step;
  const bool stage_converged = stage.converged;
  const std::vector<Match> matches =
      FindMatches(source, target, tree, pose, distance, options.max_point_gap, min_cos);
  const double scale = RobustScale(matches, options.min_scale);
  const NormalEquations e = Accumulate(matches, options.estimator, scale);
  if (e.kept < options.min_correspondences) {
    out.target_from_source = initial;
    out.overlap = source.points.empty() ? 0
                                        : static_cast<double>(matches.size()) /
                                              static_cast<double>(source.points.size());
    out.warnings.push_back(Format("no overlap: %.0f correspondences within %.3g m",
                                  static_cast<double>(e.kept), distance) +
                           " (at least " + std::to_string(options.min_correspondences) +
                           " needed); the initial pose is returned unchanged");
    return out;
  }
  out.target_from_source = pose;
  out.converged = last_stage && stage_converged;
  Summarise(e, IndependentSamples(matches, options.estimator, scale, options.information_cell),
            matches.size(), source.points.size(), options, out);
  if (!out.converged)
    out.warnings.push_back(Format("not converged: the last step turned by %.2e° and moved by "
                                  "%.2e m",
                                  last_step.head<3>().norm() * 180 / std::numbers::pi,
                                  last_step.tail<3>().norm()) +
                           " after " + std::to_string(out.iterations) + " iterations");
  return out;
}

Result<RigidTransform> PoseInitialGuess(const ScanInfo& source, const ScanInfo& target) {
  ASBUILT_ASSIGN_OR_RETURN(const RigidTransform world_from_source, FromPose(source.pose));
  ASBUILT_ASSIGN_OR_RETURN(const RigidTransform world_from_target, FromPose(target.pose));
  return Compose(Inverse(world_from_target), world_from_source);
}

Result<IcpSamples> SampleScansForIcp(const TileStore& store, const ScanInfo& source,
                                     const ScanInfo& target, const ScanIcpOptions& options) {
  static_assert(sizeof(Match) + 32 <= kIcpSourceSampleBytes - kVoxelEntryBytes);
  const std::uint64_t source_bytes = options.source_samples * kIcpSourceSampleBytes;
  if (options.memory_bytes <= source_bytes)
    return Status::InvalidArgument("--memory " + std::to_string(options.memory_bytes >> 20) +
                                   " MiB does not hold the source's " +
                                   std::to_string(options.source_samples) + " samples");
  const std::size_t by_memory = static_cast<std::size_t>((options.memory_bytes - source_bytes) /
                                                         (kVoxelEntryBytes + 24 + 16));
  const std::size_t target_points = std::min(options.target_points, by_memory);
  if (target_points < 10'000)
    return Status::InvalidArgument("--memory " + std::to_string(options.memory_bytes >> 20) +
                                   " MiB holds only " + std::to_string(target_points) +
                                   " target points (10 000 at least)");
  CloudSampling sampling;
  sampling.voxel = options.voxel;
  sampling.max_points = options.source_samples;
  IcpSamples samples;
  ASBUILT_ASSIGN_OR_RETURN(samples.source, SampleScan(store, source, sampling));
  sampling.max_points = target_points;
  ASBUILT_ASSIGN_OR_RETURN(samples.target, SampleScan(store, target, sampling));
  return samples;
}

Result<PairRegistration> RegisterScansIcp(const TileStore& store, const ScanInfo& source,
                                          const ScanInfo& target, const RigidTransform& initial,
                                          const ScanIcpOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(const IcpSamples samples,
                           SampleScansForIcp(store, source, target, options));
  return RegisterPointToPlane(samples.source, samples.target, initial, options.icp);
}

}  // namespace asbuilt
