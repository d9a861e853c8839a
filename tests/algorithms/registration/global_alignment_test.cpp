// The global alignment without pose (global_alignment.hpp) on a four-fold symmetric scene: two
// stations on two sides of a square block each see one face and the ground, so a quarter turn
// lays one view onto the other, and only what the scanners saw in front of their faces (a wall
// before one of them) tells the truth from it. Scans are ray-cast, so what a scanner saw is what
// stood first along each ray.
#include "algorithms/registration/global_alignment.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "algorithms/registration/pair_register.hpp"
#include "tests/algorithms/registration/synthetic_lines.hpp"

namespace asbuilt {
namespace {

using testing::Pose;

struct Box {
  Vec3 lo, hi;
};

// The nearest hit along origin + s·direction (s > 0) of the ground z = 0 and the boxes, within
// `range`, with its normal; nullopt where the ray leaves into the sky.
std::optional<std::pair<double, Vec3>> Cast(const Vec3& origin, const Vec3& d,
                                            std::span<const Box> boxes, double range) {
  double best = range;
  Vec3 normal{0, 0, 0};
  if (d[2] < 0 && -origin[2] / d[2] < best) best = -origin[2] / d[2], normal = {0, 0, 1};
  for (const Box& b : boxes) {  // slabs (Kay & Kajiya)
    double near = 0, far = std::numeric_limits<double>::infinity();
    int axis = -1;
    for (int k = 0; k < 3; ++k) {
      if (std::abs(d[k]) < 1e-12) {
        if (origin[k] < b.lo[k] || origin[k] > b.hi[k]) far = -1;
        continue;
      }
      double t0 = (b.lo[k] - origin[k]) / d[k], t1 = (b.hi[k] - origin[k]) / d[k];
      if (t0 > t1) std::swap(t0, t1);
      if (t0 > near) near = t0, axis = k;
      far = std::min(far, t1);
    }
    if (axis >= 0 && near <= far && near < best) {
      best = near;
      normal = {0, 0, 0};
      normal[axis] = d[axis] > 0 ? -1 : 1;
    }
  }
  if (best >= range) return std::nullopt;
  return std::pair{best, normal};
}

// A scanner at `position` turned by `yaw` degrees about z, rays every 0.4° in azimuth and
// elevation from −40° to +30°, points within 25 m in its frame with normals facing it.
ScanCloud ScanOf(const Vec3& position, double yaw, std::span<const Box> boxes) {
  const RigidTransform scanner_from_world = Inverse(Pose({0, 0, 1}, yaw, position));
  ScanCloud cloud;
  const double step = 0.4 * std::numbers::pi / 180;
  for (double e = -40 * std::numbers::pi / 180; e <= 30 * std::numbers::pi / 180; e += step)
    for (double a = 0; a < 2 * std::numbers::pi; a += step) {
      const Vec3 d{std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
      const auto hit = Cast(position, d, boxes, 25);
      if (!hit) continue;
      const Vec3 p{position[0] + hit->first * d[0], position[1] + hit->first * d[1],
                   position[2] + hit->first * d[2]};
      const Vec3 q = Apply(scanner_from_world, p), m = Rotate(scanner_from_world, hit->second);
      cloud.points.push_back({float(q[0]), float(q[1]), float(q[2])});
      cloud.normals.push_back({float(m[0]), float(m[1]), float(m[2])});
    }
  cloud.voxel = 0.05;
  return cloud;
}

// A 10 × 10 × 4 m block at the origin with three 1 × 2 m pilasters on each face (a face alone
// leaves the slide along it free), four-fold symmetric about z; station A at (2, −14) facing the
// south face past a 6 × 2.5 m wall 4 m before it, station B at (14, 2) facing the east face, 17 m
// from A: B's position turned a quarter about the block's axis is A's, and B's view turned so is
// A's but for the wall, while under the truth the stations share the ground alone.
struct SymmetricPair {
  ScanCloud source, target;  // B, A
  RigidTransform truth;      // A ← B
  RigidTransform quarter;    // A ← B: B's view laid onto A's by a quarter turn about the block
};

SymmetricPair MakePair() {
  std::vector<Box> scene{{{-5, -5, 0}, {5, 5, 4}}, {{-1, -10.2, 0}, {5, -10, 2.5}}};
  for (const double x : {-3.0, 0.0, 3.0}) {  // the south face's pilasters, turned onto the others
    scene.push_back({{x - 0.5, -7, 0}, {x + 0.5, -5, 4}});
    scene.push_back({{x - 0.5, 5, 0}, {x + 0.5, 7, 4}});
    scene.push_back({{-7, x - 0.5, 0}, {-5, x + 0.5, 4}});
    scene.push_back({{5, x - 0.5, 0}, {7, x + 0.5, 4}});
  }
  const Vec3 a{2, -14, 1.5}, b{14, 2, 1.5};
  SymmetricPair pair;
  pair.target = ScanOf(a, 10, scene);
  pair.source = ScanOf(b, -35, scene);
  pair.truth = Compose(Inverse(Pose({0, 0, 1}, 10, a)), Pose({0, 0, 1}, -35, b));
  pair.quarter = Compose(Inverse(Pose({0, 0, 1}, 10, a)),
                         Compose(Pose({0, 0, 1}, -90, {0, 0, 0}), Pose({0, 0, 1}, -35, b)));
  return pair;
}

// The global search lays B's face onto A's (a quarter turn, overlap near 1) rather than the
// truth (the ground alone); it must not come back clean. Before the visibility check it came
// back a quarter turn off with no warning; now A's wall, moved into B's frame, stands 4 m before
// the east face B saw through it: flagged "conflicts", unless a round finds the truth.
TEST(GlobalAlignment, AQuarterTurnOfAFourFoldSymmetricSceneIsFlaggedByVisibility) {
  const SymmetricPair pair = MakePair();
  const CandidateCheckOptions check;
  ASSERT_LT(CheckVisibility(pair.source, pair.target, pair.truth, check).ConflictShare(),
            check.max_conflicts)
      << "the truth itself conflicts: the test's scene is wrong";
  const RigidTransform& quarter = pair.quarter;
  EXPECT_GT(CheckVisibility(pair.source, pair.target, quarter, check).ConflictShare(),
            check.max_conflicts);

  GlobalAlignmentOptions global;
  global.rounds = 2;  // 5 s a round on the 2-core machine; each finds the quarter turn
  const auto r = AlignWithoutPose(pair.source, pair.target, global, IcpOptions{}, check);
  ASSERT_TRUE(r.ok()) << r.status().ToString();
  const double off = RotationErrorDegrees(r->target_from_source, pair.truth);
  const double shift = TranslationError(r->target_from_source, pair.truth);
  std::printf(
      "global alignment: %.3f deg and %.3f m from the truth, %.3f deg from the quarter "
      "turn, overlap %.3f, %zu warning(s)%s\n",
      off, shift, RotationErrorDegrees(r->target_from_source, quarter), r->overlap,
      r->warnings.size(), r->warnings.empty() ? "" : (": " + r->warnings.back()).c_str());
  if (off > 1 || shift > 0.05) {
    const auto flags = FlagsOf(*r);
    EXPECT_FALSE(flags.empty()) << "a pose " << off << " deg off came back clean";
  }
}

// What stands by a station (its tripod, the operator, a real scanner's near-field returns: a
// fifth of room_scan2's points lie 0.11–0.14 m from its scanner) moves with it: under the true
// pose it lies in front of what the other station saw there (here the far wall). Such samples
// are not tested.
TEST(GlobalAlignment, WhatStandsBesideAScannerIsNoConflictOfTheTruePose) {
  const std::vector<Box> scene{{{20, -20, 0}, {21, 20, 4}},  // the far wall
                               {{12, -4, 0}, {13, -2, 3}}};  // a column
  const Vec3 a{0, 0, 1.5}, b{8, 3, 1.5};
  const ScanCloud target = ScanOf(a, 0, scene);
  ScanCloud source = ScanOf(b, 20, scene);
  const RigidTransform truth = Compose(Inverse(Pose({0, 0, 1}, 0, a)), Pose({0, 0, 1}, 20, b));
  const std::size_t ring = source.points.size() / 4;
  for (std::size_t k = 0; k < ring; ++k) {  // a ring 0.3 m round B's scanner, below it
    const double azimuth = 2 * std::numbers::pi * double(k) / double(ring);
    source.points.push_back(
        {float(0.3 * std::cos(azimuth)), float(0.3 * std::sin(azimuth)), -0.4f});
    source.normals.push_back({float(-std::cos(azimuth)), float(-std::sin(azimuth)), 0});
  }
  CandidateCheckOptions check;
  EXPECT_LT(CheckVisibility(source, target, truth, check).ConflictShare(), check.max_conflicts);
  check.near_field = 0;  // every sample tested: the ring lies before the wall A saw
  EXPECT_GT(CheckVisibility(source, target, truth, check).ConflictShare(), check.max_conflicts);
}

}  // namespace
}  // namespace asbuilt
