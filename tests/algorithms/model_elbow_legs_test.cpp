// The pipe an elbow turns into, found in the points where detection missed it
// (algorithms/model/construct/elbow_search.cpp), so that automatic modelling makes the elbow from
// the two pipes with its ports shared (seed 000 §5.3, Fig 11a): the simulated rack's tee
// branches, which go up from their run, turn to +x by an LR elbow and end in a 1.5 m stub.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "algorithms/model/construct/auto_model.hpp"
#include "algorithms/model/construct/branch_search.hpp"
#include "algorithms/model/construct/flange_search.hpp"
#include "algorithms/model/construct/ports.hpp"
#include "tests/algorithms/pipe_points.hpp"

namespace asbuilt {
namespace {

constexpr double kNps6 = 0.168275, kBend = 0.2286;  // ASME B16.9 NPS 6 long radius
constexpr double kZ = 4.2, kTop = 5.5;              // the run's axis, the branch's port

// A point seen from `station`: on the side of the surface facing it (normal towards it).
void Seen(std::vector<Vec3>& points, const Eigen::Vector3d& p, const Eigen::Vector3d& normal,
          const Eigen::Vector3d& station) {
  if (normal.dot(station - p) > 0) points.push_back({p.x(), p.y(), p.z()});
}

// A cylinder's points facing `station`, every `step` metres along and about it, ±1 mm radial
// noise.
void AddCylinder(std::vector<Vec3>& points, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 double r, const Eigen::Vector3d& station, double step) {
  const Eigen::Vector3d d = (b - a).normalized(), u = d.unitOrthogonal(), w = d.cross(u);
  int k = 0;
  for (double t = 0; t <= (b - a).norm(); t += step)
    for (double angle = 0; angle < 2 * std::numbers::pi; angle += step / r) {
      const Eigen::Vector3d n = std::cos(angle) * u + std::sin(angle) * w;
      Seen(points, a + t * d + (r + 0.001 * std::sin(12.9898 * ++k)) * n, n, station);
    }
}

// The rack's branch at x = 3: up from the run (along x at kZ) to kTop, an LR elbow to +x (its
// centre at x = 3 + R, z = kTop) and a stub at z = kTop + R from x = 3 + R to 4.7286; with
// `elbow_seen` false the elbow and the branch's top 0.22 m are hidden (the rack's x = 27 branch).
std::vector<Vec3> TurningBranch(const Eigen::Vector3d& station, bool elbow_seen) {
  const double r = kNps6 / 2;
  std::vector<Vec3> points;
  AddCylinder(points, {0, 0, kZ}, {6, 0, kZ}, r, station, 0.01);
  AddCylinder(points, {3, 0, kZ + r}, {3, 0, elbow_seen ? kTop : kTop - 0.22}, r, station, 0.01);
  AddCylinder(points, {3 + kBend, 0, kTop + kBend}, {4.7286, 0, kTop + kBend}, r, station, 0.01);
  if (elbow_seen) {
    const Eigen::Vector3d centre(3 + kBend, 0, kTop);
    for (double phi = 0; phi <= 0.5 * std::numbers::pi; phi += 0.01 / kBend)
      for (double psi = 0; psi < 2 * std::numbers::pi; psi += 0.01 / r) {
        const Eigen::Vector3d radial(-std::cos(phi), 0, std::sin(phi));
        const Eigen::Vector3d n = std::cos(psi) * radial + std::sin(psi) * Eigen::Vector3d::UnitY();
        Seen(points, centre + kBend * radial + r * n, n, station);
      }
  }
  // The branch's foot lies inside the run: drop those points.
  std::erase_if(
      points, [&](const Vec3& p) { return std::hypot(p[1], p[2] - kZ) < r - 0.002 && p[2] > kZ; });
  return points;
}

ModelInputPrimitive Cylinder(std::uint32_t label, Vec3 a, Vec3 b, std::uint64_t points) {
  return testing::CylinderBetween(0, label, a, b, kNps6, points);
}

template <typename T>
std::vector<const Feature*> OfType(const AutoModel& model) {
  std::vector<const Feature*> out;
  for (const Feature& f : model.features)
    if (std::holds_alternative<T>(f.geometry)) out.push_back(&f);
  return out;
}

PointsInBox InBox(const std::vector<Vec3>& scene) {
  return [&scene](const Vec3& lo, const Vec3& hi) {
    std::vector<Vec3> inside;
    for (const Vec3& p : scene)
      if (p[0] >= lo[0] && p[1] >= lo[1] && p[2] >= lo[2] && p[0] <= hi[0] && p[1] <= hi[1] &&
          p[2] <= hi[2])
        inside.push_back(p);
    return inside;
  };
}

// The elbow made between the branch and the stub, its ports the pipes' ends, all connected; the
// branch pipe ends at the elbow's port (z = 5.5), neither past it (detection's extent took in the
// elbow's first points: 5.566 m on the rack) nor short of it (the top hidden: 5.28 m).
void ExpectTheElbowAtTheTop(const AutoModel& model) {
  ASSERT_EQ(model.counts.elbows, 1u);
  EXPECT_EQ(model.counts.elbow_legs_found, 1u);
  EXPECT_EQ(model.counts.tees, 1u);
  const Feature& elbow = *OfType<ElbowFeature>(model)[0];
  const auto& e = std::get<ElbowFeature>(elbow.geometry);
  EXPECT_NEAR(e.bend_radius, kBend, 1e-9);
  EXPECT_NEAR(e.angle, 0.5 * std::numbers::pi, 0.02);
  EXPECT_NEAR(e.centre[0], 3 + kBend, 0.005);
  EXPECT_NEAR(e.centre[2], kTop, 0.005);
  EXPECT_EQ(elbow.standard.size, "NPS 6");
  EXPECT_EQ(elbow.connections.size(), 2u);
  // The branch pipe (vertical, over the tee) ends at the elbow's port.
  bool branch_seen = false, stub_seen = false;
  for (const Feature* f : OfType<PipeFeature>(model)) {
    const auto& p = std::get<PipeFeature>(f->geometry);
    if (std::abs(p.start[0] - 3) < 0.01 && std::abs(p.end[0] - 3) < 0.01) {
      branch_seen = true;
      EXPECT_NEAR(std::max(p.start[2], p.end[2]), kTop, 0.005);
    }
    if (std::abs(p.start[2] - (kTop + kBend)) < 0.01 &&
        std::abs(p.end[2] - (kTop + kBend)) < 0.01) {
      stub_seen = true;
      EXPECT_NEAR(std::min(p.start[0], p.end[0]), 3 + kBend, 0.005);
      EXPECT_NEAR(std::max(p.start[0], p.end[0]), 4.7286, 0.05);
    }
  }
  EXPECT_TRUE(branch_seen);
  EXPECT_TRUE(stub_seen);
}

TEST(ModelAuto, ATeeBranchTurningAtAnElbowDetectionMissedGetsTheElbowAndItsLeg) {
  // Detection saw the run and the branch, its extent running 6.6 cm into the elbow; not the stub.
  const auto scene = TurningBranch({2, -3, 1.6}, true);
  const std::vector<ModelInputPrimitive> in = {Cylinder(1, {0, 0, kZ}, {6, 0, kZ}, 20000),
                                               Cylinder(2, {3, 0, 4.28}, {3, 0, 5.566}, 900)};
  AutoModelOptions options;
  options.steel = false;
  ExpectTheElbowAtTheTop(ModelPipingAutomatically(in, **Standards(), options, InBox(scene)));
}

TEST(ModelAuto, ABranchWhoseTopAndElbowAreHiddenIsCarriedToTheElbowsPort) {
  // The branch's points stop 0.22 m short of the port, the elbow shows none: the branch search
  // finds the branch (to 5.28 m), the elbow's leg is found from its open end, the elbow extends it.
  const auto scene = TurningBranch({2, -3, 1.6}, false);
  const std::vector<ModelInputPrimitive> in = {Cylinder(1, {0, 0, kZ}, {6, 0, kZ}, 20000)};
  AutoModelOptions options;
  options.steel = false;
  const AutoModel model = ModelPipingAutomatically(in, **Standards(), options, InBox(scene));
  EXPECT_EQ(model.counts.branches_found, 1u);
  ExpectTheElbowAtTheTop(model);
}

// A branch whose points cover 70° about its axis (the clean rack's line 4 tee at x = 15, seen at a
// slant past the run from the station at x = 20: 223 points over 69°) is a branch; under 80° was
// refused before, and with it the elbow on top.
TEST(BranchSearch, ABranchSeenOver70DegreesAtASlantIsFound) {
  const double r = 0.0826;
  std::vector<Vec3> points;
  AddCylinder(points, {3, 0, kZ + 0.12}, {3, 0, kZ + 1.3}, r, {8, -1, kZ + 0.6}, 0.005);
  std::erase_if(points, [&](const Vec3& p) {
    return std::abs(std::atan2(p[1], p[0] - 3)) > 35 * std::numbers::pi / 180;
  });
  BranchSearch search;
  search.origin = {0, 0, kZ};
  search.length = 6;
  search.run_radius = r;
  search.inner_radius = r + 0.12;
  const auto branches = FindBranches(search, points);
  ASSERT_EQ(branches.size(), 1u);
  EXPECT_NEAR(branches[0].at, 3, 0.003);
  EXPECT_LT(branches[0].coverage, 80 * std::numbers::pi / 180);
}

// A face seen head on at x = 1.5 across a 150A line (pipe 82.6 mm, rim 140 mm, 22 mm thick), its
// points every 5 mm over the annulus: a pair's near face (the pipe in front hides the disc inside
// its radius) is a face; a blind flange's outside face (the disc filled, 2.7 times as much annulus
// as disc, so the raw counts alone took it) is none — the flange is no pair's side lying past it.
TEST(FlangeSearch, ABlindFlangesOutsideFaceFillingItsDiscIsNoPairsFace) {
  const double r = 0.0826, rim = 0.14, th = 0.022;
  std::vector<Vec3> face, disc;
  for (double y = -rim; y <= rim; y += 0.005)
    for (double z = -rim; z <= rim; z += 0.005) {
      const double rho = std::hypot(y, z);
      if (rho > rim) continue;
      (rho > r + 0.01 ? face : disc).push_back({1.5, y, z});
    }
  std::vector<Vec3> pipe;
  AddCylinder(pipe, {0, 0, 0}, {1.5, 0, 0}, r, {3, -2, -2}, 0.01);
  FaceSearch search;
  search.length = 1.5;
  search.reach = 0.1;
  search.pipe_radius = r;
  search.rim_radius = rim;
  search.thickness = th;
  std::vector<Vec3> pair_face = pipe, blind = pipe;
  pair_face.insert(pair_face.end(), face.begin(), face.end());
  blind.insert(blind.end(), face.begin(), face.end());
  blind.insert(blind.end(), disc.begin(), disc.end());
  EXPECT_EQ(FindFlangeFaces(search, pair_face).size(), 1u);
  EXPECT_TRUE(FindFlangeFaces(search, blind).empty());
}

}  // namespace
}  // namespace asbuilt
