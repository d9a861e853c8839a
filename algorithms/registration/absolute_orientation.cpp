#include "algorithms/registration/absolute_orientation.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace asbuilt {

void AddOuter(CrossCovariance& s, const Vec3& a, const Vec3& x, double w) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      s[3 * i + j] += w * a[i] * x[j];
}

QuaternionRotation RotationFromCrossCovariance(const CrossCovariance& s) {
  // Horn writes Q from M = Σ x·aᵀ (source first); seed 001 prints eq 4.8 with S = Σ a·xᵀ, whose
  // Q as printed has the conjugate eigenvector (the rotation target → source). M_ij = S_ji.
  auto m = [&s](int i, int j) { return s[3 * (j - 1) + (i - 1)]; };
  Eigen::Matrix4d q;  // eq 4.8
  q << m(1, 1) + m(2, 2) + m(3, 3), m(2, 3) - m(3, 2), m(3, 1) - m(1, 3), m(1, 2) - m(2, 1),
      m(2, 3) - m(3, 2), m(1, 1) - m(2, 2) - m(3, 3), m(1, 2) + m(2, 1), m(3, 1) + m(1, 3),
      m(3, 1) - m(1, 3), m(1, 2) + m(2, 1), m(2, 2) - m(3, 3) - m(1, 1), m(2, 3) + m(3, 2),
      m(1, 2) - m(2, 1), m(3, 1) + m(1, 3), m(2, 3) + m(3, 2), m(3, 3) - m(1, 1) - m(2, 2);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eigen(q);  // eigenvalues ascending
  Eigen::Vector4d e = eigen.eigenvectors().col(3).normalized();
  if (e[0] < 0) e = -e;
  const double q0 = e[0], q1 = e[1], q2 = e[2], q3 = e[3];
  QuaternionRotation out;
  out.rotation.rotation = {// eq 4.9
                           q0 * q0 + q1 * q1 - q2 * q2 - q3 * q3,
                           2 * (q1 * q2 - q0 * q3),
                           2 * (q1 * q3 + q0 * q2),
                           2 * (q2 * q1 + q0 * q3),
                           q0 * q0 - q1 * q1 + q2 * q2 - q3 * q3,
                           2 * (q2 * q3 - q0 * q1),
                           2 * (q3 * q1 - q0 * q2),
                           2 * (q3 * q2 + q0 * q1),
                           q0 * q0 - q1 * q1 - q2 * q2 + q3 * q3};
  for (int k = 0; k < 4; ++k)
    out.eigenvalues[k] = eigen.eigenvalues()[3 - k];
  return out;
}

Result<RigidTransform> AbsoluteOrientation(std::span<const Vec3> source,
                                           std::span<const Vec3> target,
                                           std::span<const double> weights) {
  if (source.size() != target.size())
    return Status::InvalidArgument("absolute orientation: " + std::to_string(source.size()) +
                                   " source points against " + std::to_string(target.size()) +
                                   " target points");
  if (source.size() < 3)
    return Status::InvalidArgument("absolute orientation needs 3 point pairs, got " +
                                   std::to_string(source.size()));
  if (!weights.empty() && weights.size() != source.size())
    return Status::InvalidArgument("absolute orientation: weights do not match the points");
  double total = 0;
  Vec3 xm{0, 0, 0}, am{0, 0, 0};
  for (std::size_t k = 0; k < source.size(); ++k) {
    const double w = weights.empty() ? 1.0 : weights[k];
    total += w;
    for (int i = 0; i < 3; ++i) {
      xm[i] += w * source[k][i];
      am[i] += w * target[k][i];
    }
  }
  if (!(total > 0)) return Status::InvalidArgument("absolute orientation: total weight is not > 0");
  for (int i = 0; i < 3; ++i) {
    xm[i] /= total;
    am[i] /= total;
  }
  CrossCovariance s{};
  for (std::size_t k = 0; k < source.size(); ++k) {
    const double w = weights.empty() ? 1.0 : weights[k];
    AddOuter(s, {target[k][0] - am[0], target[k][1] - am[1], target[k][2] - am[2]},
             {source[k][0] - xm[0], source[k][1] - xm[1], source[k][2] - xm[2]}, w);
  }
  RigidTransform out = RotationFromCrossCovariance(s).rotation;
  const Vec3 rx = Rotate(out, xm);
  out.translation = {am[0] - rx[0], am[1] - rx[1], am[2] - rx[2]};  // eq 4.10
  return out;
}

}  // namespace asbuilt
