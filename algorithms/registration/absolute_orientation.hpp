// The closed-form rotation of two sets of paired vectors by the unit-quaternion eigenvector
// (Horn 1987, "Closed-form solution of absolute orientation using unit quaternions"; seed 001
// eqs 4.8–4.9, where Kamgar-Parsi's line registration uses the same solution), and Horn's
// absolute orientation of paired points built on it.
//
// Owns: the 4 × 4 symmetric matrix Q of a cross-covariance (eq 4.8), its top eigenvector and the
// rotation it gives (eq 4.9); the weighted point-set solve (centroids, then t = ã − R·x̃, eq 4.10).
// Line registration (line_registration.hpp) and target registration (target_registration.hpp)
// both call it, so the eigen-solution exists once.
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <span>

#include "storage/rigid_transform.hpp"

namespace asbuilt {

// Row-major 3 × 3 cross-covariance S = Σ w·a·xᵀ of target vectors a and source vectors x, in
// seed 001's orientation (eq 4.7: S_ij = Σ a_i·x_j).
using CrossCovariance = std::array<double, 9>;

struct QuaternionRotation {
  RigidTransform rotation;  // translation zero
  // The eigenvalues of Q, largest first: λ1 − λ2 small against λ1 means the rotation is poorly
  // fixed (paired vectors nearly all parallel, or too few).
  std::array<double, 4> eigenvalues{};
};

// The rotation R maximising Σ w·aᵀ·R·x = trace(R·Sᵀ): Horn's quaternion eigenvector of Q
// (eq 4.8) turned into a matrix (eq 4.9).
QuaternionRotation RotationFromCrossCovariance(const CrossCovariance& s);

// Adds w·a·xᵀ to `s`.
void AddOuter(CrossCovariance& s, const Vec3& a, const Vec3& x, double w);

// Horn's absolute orientation: the rigid transform minimising Σ w·|a − (R·x + t)|² over paired
// points (x from the source, a from the target; equal sizes; weights empty = all 1).
// kInvalidArgument for fewer than 3 pairs, unequal sizes, non-positive total weight.
Result<RigidTransform> AbsoluteOrientation(std::span<const Vec3> source,
                                           std::span<const Vec3> target,
                                           std::span<const double> weights = {});

}  // namespace asbuilt
