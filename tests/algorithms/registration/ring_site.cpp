#include "tests/algorithms/registration/ring_site.hpp"

#include <cmath>
#include <numbers>

#include "algorithms/registration/registration_information.hpp"

namespace asbuilt::testing {
namespace {

Vec3 RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0, 1);
  Vec3 v{normal(rng), normal(rng), normal(rng)};
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  return {v[0] / n, v[1] / n, v[2] / n};
}

RigidTransform Rotation(const Vec3& axis, double degrees, const Vec3& t) {
  auto r = FromAxisAngle(axis, degrees, t);
  return r.ok() ? *r : RigidTransform{};
}

}  // namespace

std::vector<RigidTransform> RingPoses(int count, double radius) {
  std::vector<RigidTransform> poses;
  for (int i = 0; i < count; ++i) {
    const double a = 2 * std::numbers::pi * i / count;
    const RigidTransform yaw =
        Rotation({0, 0, 1}, 40.0 * i, {radius * std::cos(a), radius * std::sin(a), 0.1 * i});
    poses.push_back(Compose(yaw, Rotation({1, 0, 0}, 0.5 * (i % 3), {0, 0, 0})));
  }
  return poses;
}

PairRegistration NoisyLink(const RigidTransform& truth_target, const RigidTransform& truth_source,
                           double sigma_deg, double sigma_m, std::mt19937_64& rng,
                           bool with_information) {
  std::normal_distribution<double> normal(0, 1);
  const Vec3 w{normal(rng) * sigma_deg, normal(rng) * sigma_deg, normal(rng) * sigma_deg};
  const double angle = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
  const RigidTransform noise =
      angle > 0 ? Rotation(w, angle,
                           {normal(rng) * sigma_m, normal(rng) * sigma_m, normal(rng) * sigma_m})
                : RigidTransform{};
  PairRegistration link;
  link.target_from_source = Compose(Compose(Inverse(truth_target), truth_source), noise);
  link.method = "truth+noise";
  link.converged = true;
  link.correspondences = 1000;
  link.overlap = 0.5;
  if (with_information) {
    // The noise is isotropic on the source side; PairRegistration carries the target side's.
    const double sr = sigma_deg * std::numbers::pi / 180;
    std::array<double, 36> source_side{};
    for (int i = 0; i < 3; ++i) {
      source_side[7 * i] = 1 / (sr * sr);
      source_side[7 * (i + 3)] = 1 / (sigma_m * sigma_m);
    }
    link.information = TargetSideInformation(source_side, link.target_from_source);
  }
  return link;
}

RigidTransform Perturbed(const RigidTransform& pose, double degrees, double metres,
                         std::mt19937_64& rng) {
  // Turned about the scanner's own origin, then shifted: it moves by exactly `metres`.
  RigidTransform moved = Compose(pose, Rotation(RandomUnit(rng), degrees, {0, 0, 0}));
  const Vec3 d = RandomUnit(rng);
  for (int i = 0; i < 3; ++i)
    moved.translation[i] += metres * d[i];
  return moved;
}

}  // namespace asbuilt::testing
