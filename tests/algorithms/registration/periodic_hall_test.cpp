// A periodic hall (a column every 5 m), the case where lines and planes cannot tell the true pose
// of two stations from a shift by bays: line matching's slides and translation prior
// (line_matching.hpp) and the visibility check of ICP's candidates (candidate_check.hpp), on
// synthetic lines and clouds whose truth is known exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "algorithms/registration/candidate_check.hpp"
#include "algorithms/registration/line_matching.hpp"
#include "tests/algorithms/registration/synthetic_lines.hpp"

namespace asbuilt {
namespace {

using testing::LineScene;
using testing::Pose;

SupportedPlane PlaneOf(const Vec3& normal, const Vec3& point, std::uint64_t points) {
  SupportedPlane p;
  p.normal = normal;
  p.centroid = point;
  p.offset = -(normal[0] * point[0] + normal[1] * point[1] + normal[2] * point[2]);
  p.points = points;
  return p;
}

// A 40 × 16 × 12 m hall in world coordinates as one station's lines and planes show it: the long
// edges of floor and ceiling with the side walls (lines along x), the floor, ceiling, side walls
// and the west end wall (planes; the end wall too far for lines where it meets the floor), and the
// columns (1 × 1 × 6 m boxes at y = ±4) at the x given — those near the station.
LineScene HallAsSeen(std::initializer_list<double> column_x) {
  LineScene scene;
  for (const double y : {-8.0, 8.0})
    for (const double z : {0.0, 12.0})
      scene.lines.push_back(testing::Segment({1, y, z}, {39, y, z}));
  scene.planes.push_back(PlaneOf({0, 0, 1}, {20, 0, 0}, 80000));
  scene.planes.push_back(PlaneOf({0, 0, -1}, {20, 0, 12}, 60000));
  scene.planes.push_back(PlaneOf({0, 1, 0}, {20, -8, 6}, 20000));
  scene.planes.push_back(PlaneOf({0, -1, 0}, {20, 8, 6}, 20000));
  scene.planes.push_back(PlaneOf({1, 0, 0}, {0, 0, 6}, 3000));
  for (const double x : column_x)
    for (const double y : {-4.0, 4.0})
      testing::AddBox(scene, {x, y, 3}, {1, 1, 6}, 0);
  return scene;
}

// The target station near x = 10 sees the columns at 7.5 and 12.5; the source station near x = 20
// those at 17.5 and 22.5 (its lines in its own frame: the world moved by the inverse truth).
struct PeriodicPair {
  LineScene source, target;
  RigidTransform truth;  // target ← source
};

PeriodicPair MakePair() {
  PeriodicPair pair;
  pair.truth = Pose({0, 0, 1}, 23, {10.7, 0.3, 0});
  pair.target = HallAsSeen({7.5, 12.5});
  pair.source = testing::Transformed(HallAsSeen({17.5, 22.5}), Inverse(pair.truth));
  return pair;
}

// Under the truth the stations share only parallel lines: no pair of shared non-parallel lines
// hypothesises it, while a shift by two bays brings the columns' lines together. Slid along the
// shared lines onto the end wall, a bay-shifted pose becomes the truth; the prior (the current
// poses, 2 m and 10° off) bounds the matching to it.
TEST(PeriodicHall, LineMatchingSlidesOntoTheEndWallWithinTheTranslationPrior) {
  const PeriodicPair pair = MakePair();
  LineMatchingOptions options;
  options.prior = Compose(pair.truth, Pose({0.3, 0.2, 1}, 10, {1.2, -1.6, 0}));
  options.prior_degrees = 30;
  options.prior_translation = 4;
  const auto matching = MatchLines(pair.source.lines, pair.target.lines, pair.source.planes,
                                   pair.target.planes, options);
  ASSERT_TRUE(matching.ok()) << matching.status().ToString();
  EXPECT_GT(matching->slides, 0u);
  EXPECT_LT(RotationErrorDegrees(matching->target_from_source, pair.truth), 0.01);
  EXPECT_LT(TranslationError(matching->target_from_source, pair.truth), 0.005);
  ASSERT_FALSE(matching->candidates.empty());
  EXPECT_LT(TranslationError(matching->candidates[0].target_from_source, pair.truth), 0.005);

  // Without the prior the best-supported pose is a shift by bays (the columns agree), and the
  // truth, supported by the shared lines and the end wall alone, is at best a lesser candidate.
  const auto unbounded =
      MatchLines(pair.source.lines, pair.target.lines, pair.source.planes, pair.target.planes);
  ASSERT_TRUE(unbounded.ok()) << unbounded.status().ToString();
  const double shift = TranslationError(unbounded->target_from_source, pair.truth);
  std::printf("periodic hall without prior: best %.3f m from the truth, %zu candidates\n", shift,
              unbounded->candidates.size());
  EXPECT_NEAR(std::fmod(shift + 2.5, 5.0), 2.5, 0.01);  // a whole number of bays
  EXPECT_GT(shift, 4.9);
}

// A scanner's view of an endless hall (floor, ceiling, side walls, columns every 5 m at y = ±4)
// within `range` of its position, with the end walls at x = 0 and 40 where `end_walls`: points on
// a 0.2 m lattice (0.1 m on the columns), normals facing the scanner, in its frame (turned by
// `yaw` degrees).
ScanCloud HallCloud(const Vec3& position, double yaw, double range, bool end_walls) {
  ScanCloud cloud;
  const RigidTransform world_from_scanner = Pose({0, 0, 1}, yaw, position);
  const RigidTransform scanner_from_world = Inverse(world_from_scanner);
  auto add = [&](const Vec3& p, const Vec3& n) {
    const double dx = p[0] - position[0], dy = p[1] - position[1], dz = p[2] - position[2];
    if (std::hypot(dx, dy, dz) > range) return;
    const Vec3 q = Apply(scanner_from_world, p);
    Vec3 m = Rotate(scanner_from_world, n);
    if (m[0] * q[0] + m[1] * q[1] + m[2] * q[2] > 0) m = {-m[0], -m[1], -m[2]};
    cloud.points.push_back({float(q[0]), float(q[1]), float(q[2])});
    cloud.normals.push_back({float(m[0]), float(m[1]), float(m[2])});
  };
  const double x0 = end_walls ? 0 : position[0] - range, x1 = end_walls ? 40 : position[0] + range;
  for (double x = x0; x <= x1; x += 0.2)
    for (double t = -8; t <= 8; t += 0.2) {
      add({x, t, -1.6}, {0, 0, 1});
      add({x, t, 8}, {0, 0, 1});
    }
  for (double x = x0; x <= x1; x += 0.2)
    for (double z = -1.6; z <= 8; z += 0.2) {
      add({x, -8, z}, {0, 1, 0});
      add({x, 8, z}, {0, 1, 0});
    }
  if (end_walls)
    for (double y = -8; y <= 8; y += 0.2)
      for (double z = -1.6; z <= 8; z += 0.2) {
        add({0, y, z}, {1, 0, 0});
        add({40, y, z}, {1, 0, 0});
      }
  for (double cx = std::ceil((x0 - 2.5) / 5) * 5 + 2.5; cx <= x1; cx += 5)
    for (const double cy : {-4.0, 4.0})
      for (double s = -0.3; s <= 0.3; s += 0.1)
        for (double z = -1.6; z <= 4; z += 0.1) {
          add({cx + s, cy - 0.3, z}, {0, 1, 0});
          add({cx + s, cy + 0.3, z}, {0, 1, 0});
          add({cx - 0.3, cy + s, z}, {1, 0, 0});
          add({cx + 0.3, cy + s, z}, {1, 0, 0});
        }
  cloud.voxel = 0.2;
  return cloud;
}

struct CloudPair {
  ScanCloud source, target;
  RigidTransform truth, bay_off;  // target ← source; the truth shifted by a bay along the hall
};

CloudPair MakeClouds(bool end_walls) {
  CloudPair pair;
  const Vec3 target_at{9.3, 0.2, 0}, source_at{20.1, -0.4, 0};
  pair.target = HallCloud(target_at, 0, 25, end_walls);
  pair.source = HallCloud(source_at, 23, 25, end_walls);
  pair.truth = Compose(Inverse(Pose({0, 0, 1}, 0, target_at)), Pose({0, 0, 1}, 23, source_at));
  pair.bay_off = Compose(Pose({0, 0, 1}, 0, {-5, 0, 0}), pair.truth);
  return pair;
}

CandidateCheckOptions CheckOptions() {
  CandidateCheckOptions o;
  o.icp.max_distance_start = 0.2;
  o.icp.max_point_gap = 0.3;
  return o;
}

// The end walls tell the bays apart: shifted by one, the source's end wall stands 5 m inside the
// hall, where the target scanner saw through to its own. The truth is chosen, with no rival.
TEST(PeriodicHall, VisibilityChoosesTheTrueBayWhereTheEndWallsAreSeen) {
  const CloudPair pair = MakeClouds(true);
  const std::vector<RigidTransform> starts{
      Compose(Pose({0, 0, 1}, 0, {-5.01, 0.01, 0}), pair.truth),
      Compose(Pose({1, 1, 1}, 0.1, {0.02, -0.01, 0.01}), pair.truth)};
  const CandidateCheck check = CheckCandidates(pair.source, pair.target, starts, CheckOptions());
  std::printf("%s\n", check.summary.c_str());
  ASSERT_EQ(check.chosen, 1u);
  EXPECT_FALSE(check.rival.has_value());
  EXPECT_LT(RotationErrorDegrees(check.results[1].target_from_source, pair.truth), 0.01);
  EXPECT_LT(TranslationError(check.results[1].target_from_source, pair.truth), 0.002);
  EXPECT_LT(check.visibility[1].ConflictShare(), 0.01);
  EXPECT_GT(check.visibility[0].ConflictShare(), 0.02);
  EXPECT_LT(CheckVisibility(pair.source, pair.target, pair.truth, CheckOptions()).ConflictShare(),
            0.01);
}

// Where neither scanner sees an end (an endless hall within their range), a shift by a bay fits
// as well as the truth: whichever is chosen, the other is its rival — ambiguous.
TEST(PeriodicHall, AShiftByABayOfAnEndlessHallIsARival) {
  const CloudPair pair = MakeClouds(false);
  const std::vector<RigidTransform> starts{pair.truth, pair.bay_off};
  const CandidateCheck check = CheckCandidates(pair.source, pair.target, starts, CheckOptions());
  std::printf("%s\n", check.summary.c_str());
  ASSERT_TRUE(check.rival.has_value());
  EXPECT_NE(*check.rival, check.chosen);
}

}  // namespace
}  // namespace asbuilt
