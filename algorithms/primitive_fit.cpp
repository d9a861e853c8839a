#include "algorithms/primitive_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "algorithms/primitive_models.hpp"
#include "algorithms/robust_weights.hpp"

namespace asbuilt {
namespace {

using Eigen::Matrix3d;
using Eigen::MatrixXd;
using Eigen::Vector3d;
using Eigen::VectorXd;
// The surfaces LM refines.
using primitive_models::A;
using primitive_models::Basis;
using primitive_models::E;
using primitive_models::MakeConeModel;
using primitive_models::MakeCylinderModel;
using primitive_models::MakePlaneModel;
using primitive_models::MakeSphereModel;
using primitive_models::MakeTorusModel;
using primitive_models::Model;

using Points = std::vector<Vector3d>;

double WeightedCost(const Model& m, const Points& q, const std::vector<double>& w) {
  double cost = 0;
  for (std::size_t i = 0; i < q.size(); ++i)
    if (w[i] > 0) {
      const double r = m.Residual(q[i], nullptr);
      cost += w[i] * r * r;
    }
  return cost;
}

// Normal equations H = Σ w g gᵀ, b = Σ w r g.
void Normal(const Model& m, const Points& q, const std::vector<double>& w, MatrixXd& H,
            VectorXd& b) {
  const int p = m.size();
  H.setZero(p, p);
  b.setZero(p);
  double g[8];
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (w[i] <= 0) continue;
    const double r = m.Residual(q[i], g);
    for (int j = 0; j < p; ++j) {
      b[j] += w[i] * r * g[j];
      for (int k = 0; k <= j; ++k)
        H(j, k) += w[i] * g[j] * g[k];
    }
  }
  H.triangularView<Eigen::StrictlyUpper>() = H.transpose();
}

// Levenberg–Marquardt with fixed weights; returns iterations used.
int LevenbergMarquardt(std::unique_ptr<Model>& model, const Points& q, const std::vector<double>& w,
                       int budget, bool& converged) {
  double cost = WeightedCost(*model, q, w);
  double lambda = 1e-3;
  MatrixXd H;
  VectorXd b;
  int used = 0;
  converged = false;
  while (used < budget) {
    Normal(*model, q, w, H, b);
    ++used;
    bool improved = false;
    while (lambda < 1e12) {
      MatrixXd damped = H;
      for (int j = 0; j < H.rows(); ++j)
        damped(j, j) += lambda * std::max(H(j, j), 1e-12);
      const VectorXd step = damped.ldlt().solve(-b);
      auto trial = model->Clone();
      trial->Apply(step);
      const double trial_cost = WeightedCost(*trial, q, w);
      if (std::isfinite(trial_cost) && trial_cost < cost) {
        const double gain = cost - trial_cost;
        model = std::move(trial);
        cost = trial_cost;
        lambda = std::max(lambda * 0.3, 1e-9);
        improved = true;
        if (gain <= 1e-12 * cost || step.norm() < 1e-12) converged = true;
        break;
      }
      lambda *= 10;
    }
    if (!improved) {
      converged = true;  // no step lowers the cost: a minimum within numerical precision
      break;
    }
    if (converged) break;
  }
  return used;
}

struct Pca {
  Vector3d mean;
  Vector3d values;   // ascending
  Matrix3d vectors;  // columns
};

Pca PcaOf(const Points& q) {
  Pca pca;
  pca.mean.setZero();
  for (const auto& p : q)
    pca.mean += p;
  pca.mean /= static_cast<double>(q.size());
  Matrix3d c = Matrix3d::Zero();
  for (const auto& p : q)
    c.noalias() += (p - pca.mean) * (p - pca.mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix3d> solver(c / static_cast<double>(q.size()));
  pca.values = solver.eigenvalues();
  pca.vectors = solver.eigenvectors();
  return pca;
}

// Kåsa circle fit of the points projected on the plane spanned by u, v: centre (in 3D, in that
// plane through the origin) and radius.
bool CircleFit(const Points& q, const Vector3d& u, const Vector3d& v, Vector3d& centre,
               double& radius) {
  Matrix3d m = Matrix3d::Zero();
  Vector3d rhs = Vector3d::Zero();
  for (const auto& p : q) {
    const double x = p.dot(u), y = p.dot(v);
    const Vector3d row(x, y, 1);
    m.noalias() += row * row.transpose();
    rhs += row * -(x * x + y * y);
  }
  const Vector3d s = m.ldlt().solve(rhs);
  const double cx = -s[0] / 2, cy = -s[1] / 2, r2 = cx * cx + cy * cy - s[2];
  if (!(r2 > 0) || !std::isfinite(r2)) return false;
  centre = cx * u + cy * v;
  radius = std::sqrt(r2);
  return true;
}

// The circle across `u`, `v` whose centre the points' normals point at: the least-squares
// intersection of the lines p + t·n in that plane, radius the median distance to it. Unlike the
// algebraic fit, a short noisy arc does not bias it towards a huge radius.
bool NormalCircle(const Points& q, const Points& n, const Vector3d& u, const Vector3d& v,
                  Vector3d& centre, double& radius) {
  if (n.size() != q.size() || q.empty()) return false;
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < q.size(); ++i) {
    Eigen::Vector2d d(n[i].dot(u), n[i].dot(v));
    if (d.norm() < 1e-6) continue;
    d.normalize();
    const Eigen::Vector2d across(-d.y(), d.x());
    const Eigen::Vector2d p(q[i].dot(u), q[i].dot(v));
    m.noalias() += across * across.transpose();
    rhs += across * across.dot(p);
  }
  if (std::abs(m.determinant()) < 1e-12 * (m.trace() * m.trace() + 1e-300)) return false;
  const Eigen::Vector2d c = m.ldlt().solve(rhs);
  std::vector<double> distances;
  for (const auto& p : q)
    distances.push_back((Eigen::Vector2d(p.dot(u), p.dot(v)) - c).norm());
  std::nth_element(distances.begin(), distances.begin() + distances.size() / 2, distances.end());
  radius = distances[distances.size() / 2];
  // Normals face the scanner and a pipe is seen from outside, so the centre lies behind the
  // points (the origin here is their centroid): along −(mean normal), at the radius. On a short
  // noisy arc the lines' intersection is poor in depth but its distance still gives the radius.
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const auto& normal : n)
    mean += Eigen::Vector2d(normal.dot(u), normal.dot(v));
  if (mean.norm() < 1e-9) return false;
  // From the coordinate-wise median point (outliers shift the centroid, not the median).
  std::vector<double> xs, ys;
  for (const auto& p : q) {
    xs.push_back(p.dot(u));
    ys.push_back(p.dot(v));
  }
  std::nth_element(xs.begin(), xs.begin() + xs.size() / 2, xs.end());
  std::nth_element(ys.begin(), ys.begin() + ys.size() / 2, ys.end());
  const Eigen::Vector2d behind =
      Eigen::Vector2d(xs[xs.size() / 2], ys[ys.size() / 2]) - radius * mean.normalized();
  centre = behind.x() * u + behind.y() * v;
  return radius > 0 && std::isfinite(radius);
}

Result<std::unique_ptr<Model>> InitialCylinder(const Points& q, const Points& n,
                                               std::optional<double> fixed_radius) {
  // Axis hypotheses: from the normals (the eigenvector of Σ n nᵀ with the smallest eigenvalue:
  // a cylinder's normals are perpendicular to its axis), the two tangent directions of the
  // points' PCA, and the best of a search over directions. On a small patch seen through noise the
  // normals alone can point the axis wrongly and Levenberg–Marquardt then settles on a huge-radius
  // cylinder that mimics a plane, so each hypothesis gets a circle fit and a short refinement on a
  // subsample, and the lowest cost wins.
  Matrix3d m = Matrix3d::Zero();
  for (const auto& normal : n)
    m.noalias() += normal * normal.transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix3d> solver(m);
  const Pca pca = PcaOf(q);
  Points sample;
  const std::size_t stride = std::max<std::size_t>(1, q.size() / 2000);
  for (std::size_t i = 0; i < q.size(); i += stride)
    sample.push_back(q[i]);
  // Plus a Fibonacci lattice of 256 directions over the hemisphere, each scored by how well the
  // points projected across it make a circle; the best few join the hypotheses.
  std::vector<std::pair<double, Vector3d>> scored;
  constexpr int kDirections = 256;
  for (int k = 0; k < kDirections; ++k) {
    const double z = 1 - (k + 0.5) / kDirections;
    const double phi = k * std::numbers::pi * (3 - std::sqrt(5.0));
    const Vector3d axis(std::sqrt(1 - z * z) * std::cos(phi), std::sqrt(1 - z * z) * std::sin(phi),
                        z);
    Vector3d u, v, centre;
    Basis(axis, u, v);
    double radius = 0;
    if (!CircleFit(sample, u, v, centre, radius)) continue;
    double cost = 0;
    for (const auto& p : sample) {
      const Vector3d w = p - centre;
      const double e = (w - w.dot(axis) * axis).norm() - radius;
      cost += e * e;
    }
    scored.emplace_back(cost, axis);
  }
  std::sort(scored.begin(), scored.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Vector3d> axes = {solver.eigenvectors().col(0), pca.vectors.col(1),
                                pca.vectors.col(2)};
  for (std::size_t k = 0; k < std::min<std::size_t>(3, scored.size()); ++k)
    axes.push_back(scored[k].second);
  std::unique_ptr<Model> best;
  double best_cost = INFINITY;
  for (const Vector3d& axis : axes) {
    Vector3d u, v;
    Basis(axis, u, v);
    for (int method = 0; method < 2; ++method) {
      Vector3d centre;
      double radius = 0;
      if (method == 0 ? !CircleFit(sample, u, v, centre, radius)
                      : !NormalCircle(q, n, u, v, centre, radius))
        continue;
      std::unique_ptr<Model> model =
          MakeCylinderModel(centre, axis, fixed_radius.value_or(radius), fixed_radius.has_value());
      // A few robust rounds, scored by the median absolute distance: a seed may hold outliers,
      // which an unweighted cost would let pick a wrong, flat hypothesis.
      std::vector<double> w(sample.size()), r(sample.size());
      auto residuals = [&] {
        for (std::size_t i = 0; i < sample.size(); ++i)
          r[i] = model->Residual(sample[i], nullptr);
      };
      for (int round = 0; round < 3; ++round) {
        residuals();  // weights from the current model, before each refinement
        std::vector<double> copy = r;
        const double scale = std::max(MadScale(copy), 1e-7);
        for (std::size_t i = 0; i < sample.size(); ++i)
          w[i] = TukeyWeight(r[i], kTukeyEfficiencyConstant * scale);
        bool converged = false;
        LevenbergMarquardt(model, sample, w, 15, converged);
      }
      residuals();
      for (double& x : r)
        x = std::abs(x);
      std::nth_element(r.begin(), r.begin() + r.size() / 2, r.end());
      const double cost = r[r.size() / 2];
      if (cost < best_cost) {
        best_cost = cost;
        best = std::move(model);
      }
    }
  }
  if (!best)
    return Status::InvalidArgument(
        "the points do not lie on a cylinder (no circle across any "
        "axis hypothesis)");
  return best;
}

Result<std::unique_ptr<Model>> Initial(PrimitiveType type, const Points& q, const Points& n,
                                       const Vector3d& viewpoint, const FitOptions& options) {
  switch (type) {
    case PrimitiveType::kPlane: {
      const Pca pca = PcaOf(q);
      Vector3d normal = pca.vectors.col(0);
      Vector3d towards = viewpoint - pca.mean;
      if (!n.empty()) {
        towards.setZero();
        for (const auto& x : n)
          towards += x;
      }
      if (normal.dot(towards) < 0) normal = -normal;
      return std::unique_ptr<Model>(MakePlaneModel(normal, -normal.dot(pca.mean)));
    }
    case PrimitiveType::kSphere: {
      Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
      Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
      for (const auto& p : q) {
        const Eigen::Vector4d row(p.x(), p.y(), p.z(), 1);
        m.noalias() += row * row.transpose();
        rhs += row * -p.squaredNorm();
      }
      const Eigen::Vector4d s = m.ldlt().solve(rhs);
      const Vector3d centre = -s.head<3>() / 2;
      const double r2 = centre.squaredNorm() - s[3];
      if (!(r2 > 0)) return Status::InvalidArgument("the points do not lie on a sphere");
      return std::unique_ptr<Model>(MakeSphereModel(centre, std::sqrt(r2)));
    }
    case PrimitiveType::kCylinder:
      return InitialCylinder(q, n, options.fixed_radius);
    case PrimitiveType::kCone: {
      // ρ = r0 + t·h by least squares about a given axis.
      auto cone_about = [&](Vector3d axis, const Vector3d& point) -> std::unique_ptr<Model> {
        Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
        Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
        for (const auto& p : q) {
          const Vector3d w = p - point;
          const double h = w.dot(axis), rho = (w - h * axis).norm();
          const Eigen::Vector2d row(1, h);
          m.noalias() += row * row.transpose();
          rhs += row * rho;
        }
        Eigen::Vector2d s = m.ldlt().solve(rhs);
        if (s[1] < 0) {
          axis = -axis;
          s[1] = -s[1];
        }
        const double angle = std::max(std::atan(s[1]), 1e-3);
        return MakeConeModel(point, axis, s[0], angle);
      };
      auto cost_of = [&](const Model& model) {
        double cost = 0;
        for (const auto& p : q) {
          const double r = model.Residual(p, nullptr);
          cost += r * r;
        }
        return std::isfinite(cost) ? cost : INFINITY;
      };
      // Hypothesis 1: about the cylinder's axis (good for slender cones).
      ASBUILT_ASSIGN_OR_RETURN(auto cylinder, InitialCylinder(q, n, std::nullopt));
      const Primitive c = cylinder->Get();
      std::unique_ptr<Model> best = cone_about(E(c.axis_dir), E(c.axis_point));
      // Hypothesis 2: from the normals. A cone's normals make one angle with its axis, so the
      // axis is the direction along which they vary least (the smallest eigenvector of their
      // centred scatter), and every normal line crosses the axis: the axis point is the
      // least-squares meeting point of the normal lines projected across it. The cylinder's
      // axis (Σ n nᵀ, uncentred) misleads on a wide cone such as a capital.
      Vector3d mean_normal = Vector3d::Zero();
      for (const auto& x : n)
        mean_normal += x;
      mean_normal /= static_cast<double>(n.size());
      Matrix3d scatter = Matrix3d::Zero();
      for (const auto& x : n)
        scatter.noalias() += (x - mean_normal) * (x - mean_normal).transpose();
      const Eigen::SelfAdjointEigenSolver<Matrix3d> spread(scatter);
      const Vector3d axis = spread.eigenvectors().col(0);
      Vector3d u, v;
      Basis(axis, u, v);
      Eigen::Matrix2d m = Eigen::Matrix2d::Zero();
      Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
      for (std::size_t i = 0; i < q.size(); ++i) {
        Eigen::Vector2d d(n[i].dot(u), n[i].dot(v));
        if (d.norm() < 1e-6) continue;
        d.normalize();
        const Eigen::Matrix2d across = Eigen::Matrix2d::Identity() - d * d.transpose();
        m += across;
        rhs += across * Eigen::Vector2d(q[i].dot(u), q[i].dot(v));
      }
      const Eigen::FullPivLU<Eigen::Matrix2d> lu(m);
      if (lu.isInvertible()) {
        const Eigen::Vector2d centre = lu.solve(rhs);
        auto from_normals = cone_about(axis, centre[0] * u + centre[1] * v);
        if (cost_of(*from_normals) < cost_of(*best)) best = std::move(from_normals);
      }
      return best;
    }
    case PrimitiveType::kTorus: {
      // The tube: a cylinder fit of the whole set approximates the tube's radius.
      ASBUILT_ASSIGN_OR_RETURN(auto tube, InitialCylinder(q, n, std::nullopt));
      std::vector<double> ones(q.size(), 1.0);
      bool converged = false;
      LevenbergMarquardt(tube, q, ones, 20, converged);
      const Primitive t = tube->Get();
      Points spine(q.size());
      for (std::size_t i = 0; i < q.size(); ++i) {
        const Vector3d w = q[i] - E(t.axis_point);
        const Vector3d radial = w - w.dot(E(t.axis_dir)) * E(t.axis_dir);
        const Vector3d outward = n[i].dot(radial) >= 0 ? n[i] : Vector3d(-n[i]);
        spine[i] = q[i] - t.radius * outward;
      }
      const Pca pca = PcaOf(spine);
      const Vector3d axis = pca.vectors.col(0);
      Vector3d u, v, centre;
      Basis(axis, u, v);
      Points centred(spine.size());
      for (std::size_t i = 0; i < spine.size(); ++i)
        centred[i] = spine[i] - pca.mean;
      double major = 0;
      if (!CircleFit(centred, u, v, centre, major))
        return Status::InvalidArgument(
            "the points do not lie on a torus (the tube centres "
            "make no circle)");
      return std::unique_ptr<Model>(MakeTorusModel(centre + pca.mean, axis, major, t.radius));
    }
  }
  return Status::InvalidArgument("unknown surface type");
}

int MinimumPoints(PrimitiveType type) {
  switch (type) {
    case PrimitiveType::kPlane:
      return 3;
    case PrimitiveType::kSphere:
      return 4;
    case PrimitiveType::kCylinder:
      return 5;
    case PrimitiveType::kCone:
      return 6;
    case PrimitiveType::kTorus:
      return 7;
  }
  return 3;
}

// The primitive moved by `shift` (undoing the centring).
Primitive Shifted(Primitive p, const Vector3d& shift) {
  const Vec3 s = A(shift);
  for (int k = 0; k < 3; ++k) {
    p.axis_point[k] += s[k];
    p.center[k] += s[k];
  }
  if (p.type == PrimitiveType::kPlane) p.offset -= E(p.normal).dot(shift);
  return p;
}

// The model of `p` in coordinates centred on `centroid`.
std::unique_ptr<Model> ModelOf(const Primitive& p, const Vector3d& centroid,
                               const FitOptions& options) {
  switch (p.type) {
    case PrimitiveType::kPlane:
      return MakePlaneModel(E(p.normal), p.offset + E(p.normal).dot(centroid));
    case PrimitiveType::kCylinder:
      return MakeCylinderModel(E(p.axis_point) - centroid, E(p.axis_dir),
                               options.fixed_radius.value_or(p.radius),
                               options.fixed_radius.has_value());
    case PrimitiveType::kCone:
      return MakeConeModel(E(p.axis_point) - centroid, E(p.axis_dir), p.radius, p.half_angle);
    case PrimitiveType::kSphere:
      return MakeSphereModel(E(p.center) - centroid, p.radius);
    case PrimitiveType::kTorus:
      return MakeTorusModel(E(p.center) - centroid, E(p.axis_dir), p.major_radius, p.minor_radius);
  }
  return nullptr;
}

}  // namespace

Result<FitResult> FitPrimitive(PrimitiveType type, std::span<const Vec3> points,
                               std::span<const Vec3> normals, const FitOptions& options) {
  const int minimum = MinimumPoints(type);
  if (points.size() < static_cast<std::size_t>(minimum))
    return Status::InvalidArgument("a " + std::string(PrimitiveTypeName(type)) +
                                   " needs at least " + std::to_string(minimum) + " points, got " +
                                   std::to_string(points.size()));
  const bool needs_normals = type == PrimitiveType::kCylinder || type == PrimitiveType::kCone ||
                             type == PrimitiveType::kTorus;
  // A start skips the initialisation, the one user of the normals.
  const bool started = options.start && options.start->type == type;
  if (needs_normals && !started && normals.size() != points.size())
    return Status::InvalidArgument("fitting a " + std::string(PrimitiveTypeName(type)) +
                                   " needs one normal per point");
  if (options.fixed_radius && type != PrimitiveType::kCylinder)
    return Status::InvalidArgument("a fixed radius applies to cylinders only");
  // Centred on the centroid, so that coordinates far from the origin keep their precision.
  Vector3d centroid = Vector3d::Zero();
  for (const Vec3& p : points)
    centroid += E(p);
  centroid /= static_cast<double>(points.size());
  Points q(points.size()), n;
  for (std::size_t i = 0; i < points.size(); ++i)
    q[i] = E(points[i]) - centroid;
  if (normals.size() == points.size()) {
    n.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i)
      n[i] = E(normals[i]).normalized();
  }
  const Pca spread = PcaOf(q);
  if (!(spread.values[2] > 1e-16) || spread.values[1] < 1e-10 * spread.values[2])
    return Status::InvalidArgument("the points are degenerate (all at one place or on a line)");

  std::unique_ptr<Model> model;
  if (started) {
    model = ModelOf(*options.start, centroid, options);
  } else {
    ASBUILT_ASSIGN_OR_RETURN(model, Initial(type, q, n, -centroid, options));
  }
  // Large sets: the robust rounds run on an even subsample, the last round on every point.
  constexpr std::size_t kSample = 100000;
  Points sample;
  if (q.size() > 2 * kSample) {
    const std::size_t stride = q.size() / kSample;
    for (std::size_t i = 0; i < q.size(); i += stride)
      sample.push_back(q[i]);
  }
  FitResult result;
  std::vector<double> residuals;
  auto scale_of = [&](const Model& m, const Points& set) {
    residuals.resize(set.size());
    for (std::size_t i = 0; i < set.size(); ++i)
      residuals[i] = m.Residual(set[i], nullptr);
    std::vector<double> copy = residuals;
    return std::max(MadScale(copy), 1e-7);
  };
  auto weights_of = [&](const Model& m, const Points& set, std::vector<double>& w) {
    const double scale = scale_of(m, set);
    w.resize(set.size());
    for (std::size_t i = 0; i < set.size(); ++i)
      w[i] = options.robust ? TukeyWeight(residuals[i], kTukeyEfficiencyConstant * scale) : 1.0;
    return scale;
  };
  int budget = options.max_iterations;
  std::vector<double> w;
  const int rounds = options.robust ? 6 : 1;
  for (int round = 0; round < rounds && budget > 0; ++round) {
    const bool last = round == rounds - 1;
    const Points& set = (!sample.empty() && !last) ? sample : q;
    if (options.robust) {
      weights_of(*model, set, w);
    } else {
      w.assign(set.size(), 1.0);
    }
    const Primitive before = model->Get();
    bool converged = false;
    const int used =
        LevenbergMarquardt(model, set, w, last ? budget : std::min(budget, 15), converged);
    budget -= used;
    result.iterations += used;
    result.converged = converged;
    // Stop early once a round no longer moves the surface (robust rounds on the full set).
    const Primitive after = model->Get();
    const double moved =
        std::abs(SignedDistance(before, {0, 0, 0}) - SignedDistance(after, {0, 0, 0}));
    if (sample.empty() && round > 0 && moved < 1e-9) break;
  }
  // Statistics on every point at the solution.
  if (options.robust) {
    result.scale = weights_of(*model, q, w);
  } else {
    result.scale = scale_of(*model, q);
    w.assign(q.size(), 1.0);
  }
  double sum2 = 0;
  const double threshold = options.inlier_threshold_sigmas * result.scale;
  for (double r : residuals)
    if (std::abs(r) <= threshold) {
      sum2 += r * r;
      ++result.inliers;
    }
  result.rms = result.inliers ? std::sqrt(sum2 / static_cast<double>(result.inliers)) : 0;
  MatrixXd H;
  VectorXd b;
  Normal(*model, q, w, H, b);
  double weighted2 = 0, weight = 0;
  for (std::size_t i = 0; i < q.size(); ++i) {
    weighted2 += w[i] * residuals[i] * residuals[i];
    weight += w[i];
  }
  const double dof = std::max(1.0, weight - model->size());
  const MatrixXd covariance =
      (weighted2 / dof) * H.completeOrthogonalDecomposition().pseudoInverse();
  result.uncertainty = model->Uncertainty(covariance);
  result.primitive = Shifted(model->Get(), centroid);
  return result;
}

}  // namespace asbuilt
