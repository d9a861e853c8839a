// A synthetic site for the pose graph tests: stations on a ring with exact poses, and links
// between them measured with Gaussian noise of known σ (with the matching information), one of
// them optionally wrong.
// Thread-safety: value types and pure functions.
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "algorithms/registration/registration_types.hpp"
#include "storage/rigid_transform.hpp"

namespace asbuilt::testing {

// `count` stations on a circle of `radius` metres, each turned (yaw) and tilted a little.
std::vector<RigidTransform> RingPoses(int count, double radius);

// truth_target⁻¹ ∘ truth_source, perturbed by a rotation of σ_deg per axis and a translation of
// σ_m per axis; information diag(1/σ²) in radians and metres (zero when `with_information` is
// false).
PairRegistration NoisyLink(const RigidTransform& truth_target, const RigidTransform& truth_source,
                           double sigma_deg, double sigma_m, std::mt19937_64& rng,
                           bool with_information = true);

// `pose` turned by `degrees` about a random axis through its origin and shifted by `metres` in a
// random direction.
RigidTransform Perturbed(const RigidTransform& pose, double degrees, double metres,
                         std::mt19937_64& rng);

}  // namespace asbuilt::testing
