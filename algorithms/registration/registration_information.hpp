// The information matrix (inverse covariance) of a pairwise registration, for the pose graph:
// over δ = (rotation vector ω, translation τ) applied on the target side, T ← exp(δ)·T, so a
// source point p moves to q = T·p and then by ω × q + τ.
//
// Owns: the Gauss–Newton information JᵀJ/σ² of the two kinds of correspondence registration
// keeps by name: points to points (sphere targets) and segments to infinite lines (each line
// counts as one sample: the mean of JᵀJ over its segment, J the offset across the target line).
// A direction no correspondence constrains (along a corridor's lines) gets zero information.
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <span>

#include "algorithms/registration/registration_types.hpp"

namespace asbuilt {

// `source[k]` (its segment; the unit segment from its point where it has none) matched to the
// infinite `target[k]`; sigma the residual scale, metres (> 0).
std::array<double, 36> LineInformation(const RigidTransform& target_from_source,
                                       std::span<const PlaneLine> source,
                                       std::span<const PlaneLine> target, double sigma);

// `source[k]` matched to a target point (only the transformed source points matter).
std::array<double, 36> PointInformation(const RigidTransform& target_from_source,
                                        std::span<const Vec3> source, double sigma);

}  // namespace asbuilt
