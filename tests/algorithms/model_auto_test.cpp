// Automatic modelling of piping from world-frame primitives (algorithms/model/construct/
// auto_model.hpp) on primitives laid out as detection reports them: runs seen in pieces and from
// two scans, flanges, an elbow, a tee and a reducer; what it cannot explain, with the reason.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "algorithms/model/construct/auto_model.hpp"
#include "algorithms/model/construct/branch_search.hpp"
#include "algorithms/model/construct/flange_search.hpp"
#include "algorithms/model/construct/ports.hpp"
#include "algorithms/model/construct/reducer_search.hpp"
#include "algorithms/model/construct/world_primitives.hpp"
#include "tests/algorithms/pipe_points.hpp"

namespace asbuilt {
namespace {

const StandardsCatalogue& Catalogue() {
  return **Standards();
}

// A detected cylinder from a to b (its axis_point at a, the extent 0..|b − a|).
ModelInputPrimitive Cylinder(std::uint32_t scan, std::uint32_t label, Vec3 a, Vec3 b, double od,
                             std::uint64_t points = 5000) {
  return testing::CylinderBetween(scan, label, a, b, od, points);
}

template <typename T>
std::vector<const Feature*> OfType(const AutoModel& model) {
  std::vector<const Feature*> out;
  for (const Feature& f : model.features)
    if (std::holds_alternative<T>(f.geometry)) out.push_back(&f);
  return out;
}

constexpr double kNps8 = 0.219075, kNps6 = 0.168275, kNps4 = 0.1143;

TEST(ModelAuto, RunWithFlangePairElbowTeeAndReducerIsConnectedEndToEnd) {
  const double z = 4.2;
  std::vector<ModelInputPrimitive> in = {
      // An NPS 8 run along x seen in two pieces (a column in front) and by a second scan.
      Cylinder(0, 1, {0, 0, z}, {4.9, 0, z}, kNps8),
      Cylinder(0, 2, {5.4, 0, z}, {9.95, 0, z}, kNps8), Cylinder(1, 7, {3, 0, z}, {8, 0, z}, kNps8),
      // A flange pair at x = 10 (the rims of both flanges as one short cylinder).
      Cylinder(0, 3, {9.97, 0, z}, {10.03, 0, z}, 0.3429, 300),
      Cylinder(0, 4, {10.1, 0, z}, {15.6, 0, z}, kNps8),
      // A reducer NPS 8 → 6 between x = 15.6 and 16.0 (the cone itself not detected).
      Cylinder(0, 5, {16.0, 0, z}, {21.5, 0, z}, kNps6),
      // An elbow down at x = 22 (not detected: the pipes' axes meet) and the riser.
      Cylinder(0, 6, {22, 0, z - 0.5}, {22, 0, 0.8}, kNps6),
      // A tee branch up from the first run at x = 2.
      Cylinder(0, 8, {2, 0, z + 0.3}, {2, 0, 6}, kNps4),
      // Not piping: a vessel and an odd size.
      Cylinder(0, 9, {0, 5, 1}, {6, 5, 1}, 2.4), Cylinder(0, 10, {0, 8, 1}, {1, 8, 1}, 0.196)};
  const AutoModel model = ModelPipingAutomatically(in, Catalogue(), {});
  EXPECT_EQ(model.counts.elbows, 1u);
  EXPECT_EQ(model.counts.tees, 1u);
  EXPECT_EQ(model.counts.reducers, 1u);
  EXPECT_EQ(model.counts.flanges, 2u);
  // The run before and after the tee, after the flanges, the NPS 6, the riser, the branch.
  EXPECT_EQ(model.counts.pipes, 6u);
  ASSERT_EQ(model.unexplained.size(), 2u);
  EXPECT_NE(model.unexplained[0].why.find("vessel"), std::string::npos);
  EXPECT_NE(model.unexplained[1].why.find("no standard pipe"), std::string::npos);
  // The elbow is the standard NPS 6 long radius, turning 90° down.
  const auto elbows = OfType<ElbowFeature>(model);
  ASSERT_EQ(elbows.size(), 1u);
  const auto& elbow = std::get<ElbowFeature>(elbows[0]->geometry);
  EXPECT_NEAR(elbow.bend_radius, 0.2286, 1e-9);
  EXPECT_NEAR(elbow.angle, std::numbers::pi / 2, 1e-6);
  EXPECT_NEAR(elbow.centre[0], 22 - 0.2286, 1e-3);
  EXPECT_NEAR(elbow.centre[2], z - 0.2286, 1e-3);
  // Every port but the two open ends (the run's start, the riser's foot) and the branch's top
  // meets another part's: the model is connected end to end.
  std::size_t ports = 0, connected = 0;
  for (const Feature& f : model.features) {
    ports += FeaturePorts(f).size();
    connected += f.connections.size();
  }
  EXPECT_EQ(ports - connected, 3u);
  // The first run's pipe carries the sources of both scans.
  bool both_scans = false;
  for (const auto* pipe : OfType<PipeFeature>(model)) {
    bool scan0 = false, scan1 = false;
    for (const auto& s : pipe->sources)
      (s.scan_id == 0 ? scan0 : scan1) = true;
    both_scans |= scan0 && scan1;
    EXPECT_EQ(pipe->standard.standard.empty(), false) << pipe->name;
  }
  EXPECT_TRUE(both_scans);
  // Ids 1..n and connections both ways.
  for (std::size_t i = 0; i < model.features.size(); ++i) {
    EXPECT_EQ(model.features[i].id, i + 1);
    for (const Connection& c : model.features[i].connections) {
      const Feature& other = model.features[c.other - 1];
      bool back = false;
      for (const Connection& d : other.connections)
        back |= d.other == model.features[i].id && d.other_port == c.port && d.port == c.other_port;
      EXPECT_TRUE(back) << model.features[i].name << " → " << other.name;
    }
  }
}

TEST(ModelAuto, RunsOfTwoAxesOrTwoSizesStayApartAndAFarGapIsNoElbow) {
  const double z = 4.2;
  std::vector<ModelInputPrimitive> in = {
      Cylinder(0, 1, {0, 0, z}, {5, 0, z}, kNps8),
      Cylinder(0, 2, {0, 0.4, z}, {5, 0.4, z}, kNps8),         // a parallel line 0.4 m away
      Cylinder(0, 3, {8.5, 0, z - 0.5}, {8.5, 0, 1}, kNps8)};  // axes meet 3.5 m past the end
  const AutoModel model = ModelPipingAutomatically(in, Catalogue(), {});
  EXPECT_EQ(model.counts.pipes, 3u);
  EXPECT_EQ(model.counts.elbows, 0u);
  for (const Feature& f : model.features)
    EXPECT_TRUE(f.connections.empty()) << f.name;
}

TEST(ModelAuto, ACylinderShorterThanItsDiameterOrAFewCentimetresIsNoPipe) {
  // The rack's beam undersides straight over a station: 0.12 m "pipes" of 27 and 42 mm, where
  // the lattice bends every surface; a 0.2 m piece of NPS 4 is a pipe.
  const double z = 3.74;
  std::vector<ModelInputPrimitive> in = {Cylinder(0, 1, {6, 0, z}, {6, 0.12, z}, 0.0267, 490),
                                         Cylinder(0, 2, {48, 0, z}, {48, 0.12, z}, 0.0422, 408),
                                         Cylinder(0, 3, {20, 0, z}, {20.2, 0, z}, kNps4, 900)};
  const AutoModel model = ModelPipingAutomatically(in, Catalogue(), {});
  EXPECT_EQ(model.counts.pipes, 1u);
  ASSERT_EQ(model.unexplained.size(), 2u);
  for (const auto& u : model.unexplained)
    EXPECT_NE(u.why.find("too short for a pipe"), std::string::npos) << u.why;
}

TEST(ModelAuto, WorldPrimitivesFollowTheScanPose) {
  DetectResult detection;
  DetectedPrimitive p;
  p.id = 4;
  p.fit.primitive.type = PrimitiveType::kPlane;
  p.fit.primitive.normal = {1, 0, 0};
  p.fit.primitive.offset = -2;  // x = 2 in the scanner frame
  p.points = 100;
  detection.primitives.push_back(p);
  // World ← scanner: 90° about z, then 10 m along y.
  const std::array<double, 16> pose = {0, -1, 0, 0, 1, 0, 0, 10, 0, 0, 1, 0, 0, 0, 0, 1};
  const auto world = WorldPrimitives(detection, 3, pose);
  ASSERT_EQ(world.size(), 1u);
  EXPECT_EQ(world[0].scan_id, 3u);
  EXPECT_EQ(world[0].label, 4u);
  // The scanner's x = 2 is the world's y = 12: normal (0, 1, 0), offset −12.
  EXPECT_NEAR(world[0].surface.normal[1], 1, 1e-12);
  EXPECT_NEAR(world[0].surface.offset, -12, 1e-12);
}

}  // namespace
}  // namespace asbuilt

namespace asbuilt {
namespace {

// Points on a ring of `radius` about the x axis at x in [x0, x1] (a point every 10 mm, at least
// 4), over the angles [a0, a1].
std::vector<Vec3> Ring(double radius, double x0, double x1, double a0, double a1, int n) {
  std::vector<Vec3> points;
  const int along = std::max(4, static_cast<int>((x1 - x0) / 0.01));
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < along; ++k) {
      const double a = a0 + (a1 - a0) * i / (n - 1), x = x0 + (x1 - x0) * k / (along - 1);
      points.push_back({x, radius * std::cos(a), radius * std::sin(a)});
    }
  return points;
}

TEST(FlangeSearch, FindsARimSeenFromOneSideAndNotANarrowSectorOrALongBand) {
  RimSearch search;
  search.length = 10;
  search.rim_radius = 0.17145;  // NPS 8 class 150
  search.thickness = 0.0284;
  std::vector<Vec3> points = Ring(search.rim_radius, 4.972, 5.028, -1.5, 1.5, 40);  // a pair
  // A branch's sides crossing the rim's radius over a narrow sector, at x = 2.
  const auto branch = Ring(search.rim_radius, 1.95, 2.0, 1.2, 1.9, 20);
  points.insert(points.end(), branch.begin(), branch.end());
  // A long band at that radius (another pipe's surface touching it), x in [7, 9].
  const auto band = Ring(search.rim_radius, 7, 9, -1.5, 1.5, 40);
  points.insert(points.end(), band.begin(), band.end());
  // The pipe's own surface, inside the rim's radius.
  const auto pipe = Ring(0.1095, 0, 10, -1.5, 1.5, 200);
  points.insert(points.end(), pipe.begin(), pipe.end());
  const auto rims = FindRims(search, points);
  ASSERT_EQ(rims.size(), 1u);
  EXPECT_NEAR(0.5 * (rims[0].from + rims[0].to), 5.0, 0.01);
  EXPECT_GT(rims[0].coverage, 2.9);
}

TEST(ModelAuto, TheFlangeSearchCutsARunAtARimDetectionMissed) {
  const double z = 4.2;
  std::vector<ModelInputPrimitive> in = {Cylinder(0, 1, {0, 0, z}, {10, 0, z}, kNps8)};
  const PointsInBox points = [&](const Vec3&, const Vec3&) {
    std::vector<Vec3> ring = Ring(0.17145, 4.972, 5.028, -1.5, 1.5, 40);
    for (Vec3& p : ring)
      p[2] += z;
    return ring;
  };
  const AutoModel model = ModelPipingAutomatically(in, Catalogue(), {}, points);
  EXPECT_EQ(model.counts.rims_found, 1u);
  EXPECT_EQ(model.counts.flanges, 2u);
  EXPECT_EQ(model.counts.pipes, 2u);
  for (const Feature* f : OfType<FlangeFeature>(model))
    EXPECT_NEAR(std::get<FlangeFeature>(f->geometry).face[0], 5.0, 0.01);
}

}  // namespace
}  // namespace asbuilt

namespace asbuilt {
namespace {

// Points on the side of a cylinder (axis a → b, radius r) facing `station`, every `step` metres
// along and about it, with deterministic ±1 mm radial noise: a scan's view of a pipe.
std::vector<Vec3> SeenCylinder(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r,
                               const Eigen::Vector3d& station, double step) {
  const Eigen::Vector3d d = (b - a).normalized(), u = d.unitOrthogonal(), w = d.cross(u);
  const double length = (b - a).norm();
  std::vector<Vec3> points;
  int k = 0;
  for (double t = 0; t <= length; t += step)
    for (double angle = 0; angle < 2 * std::numbers::pi; angle += step / r) {
      const Eigen::Vector3d normal = std::cos(angle) * u + std::sin(angle) * w;
      const Eigen::Vector3d p = a + t * d + (r + 0.001 * std::sin(12.9898 * ++k)) * normal;
      if (normal.dot(station - p) <= 0) continue;  // the far side
      points.push_back({p.x(), p.y(), p.z()});
    }
  return points;
}

// A run along x at z = 4.2 with an NPS 6 branch up at x = 3, seen from a station below and
// beside it; beside it a parallel pipe and under it a steel beam's flat face, which are not
// branches.
std::vector<Vec3> TeeScene(const Eigen::Vector3d& station) {
  const double z = 4.2, r = kNps6 / 2;
  auto points = SeenCylinder({0, 0, z}, {6, 0, z}, r, station, 0.01);
  const auto branch = SeenCylinder({3, 0, z + r}, {3, 0, z + 1.2}, r, station, 0.01);
  const auto beside = SeenCylinder({0, 0.6, z}, {6, 0.6, z}, kNps4 / 2, station, 0.01);
  points.insert(points.end(), branch.begin(), branch.end());
  points.insert(points.end(), beside.begin(), beside.end());
  for (double y = -0.8; y <= 0.8; y += 0.01)  // the beam's underside across the run at x = 1
    for (double x = 0.9; x <= 1.1; x += 0.01)
      points.push_back({x, y, z - r - 0.2});
  // The branch's inside end, where it meets the run, lies inside the run: drop those points.
  std::erase_if(points,
                [&](const Vec3& p) { return std::hypot(p[1], p[2] - z) < r - 0.002 && p[2] > z; });
  return points;
}

TEST(BranchSearch, FindsABranchDetectionMissedAndNotAParallelPipeOrABeam) {
  const Eigen::Vector3d station(2, -3, 1.6);
  const auto points = TeeScene(station);
  BranchSearch search;
  search.origin = {0, 0, 4.2};
  search.axis = {1, 0, 0};
  search.length = 6;
  search.run_radius = kNps6 / 2;
  search.inner_radius = kNps6 / 2 + 0.12;
  const auto branches = FindBranches(search, points);
  ASSERT_EQ(branches.size(), 1u);
  EXPECT_NEAR(branches[0].at, 3, 0.003);
  EXPECT_NEAR(branches[0].direction[2], 1, 1e-4);
  EXPECT_NEAR(branches[0].diameter, kNps6, 0.002);
  EXPECT_GT(branches[0].coverage, 2.5);  // half the branch, seen from one side
  EXPECT_NEAR(branches[0].to, 1.2, 0.02);
}

TEST(ModelAuto, ABranchFoundInThePointsMakesATeeWithTheRunCutAtIt) {
  const double z = 4.2;
  // Detection saw the run and the parallel pipe, not the branch.
  std::vector<ModelInputPrimitive> in = {Cylinder(0, 1, {0, 0, z}, {6, 0, z}, kNps6),
                                         Cylinder(0, 2, {0, 0.6, z}, {6, 0.6, z}, kNps4)};
  const auto scene = TeeScene({2, -3, 1.6});
  const PointsInBox points = [&](const Vec3& lo, const Vec3& hi) {
    std::vector<Vec3> inside;
    for (const Vec3& p : scene)
      if (p[0] >= lo[0] && p[1] >= lo[1] && p[2] >= lo[2] && p[0] <= hi[0] && p[1] <= hi[1] &&
          p[2] <= hi[2])
        inside.push_back(p);
    return inside;
  };
  const AutoModel model = ModelPipingAutomatically(in, Catalogue(), {}, points);
  EXPECT_EQ(model.counts.branches_found, 1u);
  ASSERT_EQ(model.counts.tees, 1u);
  const auto& tee = std::get<TeeFeature>(OfType<TeeFeature>(model)[0]->geometry);
  EXPECT_NEAR(tee.branch_origin[0], 3, 0.003);
  EXPECT_NEAR(tee.branch_origin[2], z, 0.002);
  EXPECT_NEAR(tee.branch_end[2] - tee.branch_origin[2], 0.143, 0.001);  // NPS 6 C, ASME B16.9
  EXPECT_EQ(OfType<TeeFeature>(model)[0]->standard.size, "NPS 6");
  // The run before and after the tee, the branch beyond it, the parallel pipe; all the tee's
  // ports connected.
  EXPECT_EQ(model.counts.pipes, 4u);
  EXPECT_EQ(OfType<TeeFeature>(model)[0]->connections.size(), 3u);
}

}  // namespace
}  // namespace asbuilt

namespace asbuilt {
namespace {

// Points seen on an NPS 8 × 6 concentric reducer (ASME B16.9 H = 152.4 mm) starting at x = 4 and
// on both pipes either side, ±1 mm radial noise, over the half facing −y.
TEST(ReducerSearch, SlidesTheStandardFittingToWhereItsProfileFitsThePoints) {
  const double large = kNps8 / 2, small = kNps6 / 2, h = 0.1524;
  std::vector<Vec3> points;
  int k = 0;
  for (double x = 3.5; x <= 4.7; x += 0.005)
    for (double a = std::numbers::pi; a < 2 * std::numbers::pi; a += 0.05) {
      const double r = x < 4 ? large : x > 4 + h ? small : large + (small - large) * (x - 4) / h;
      const double rn = r + 0.001 * std::sin(78.233 * ++k);
      points.push_back({x, rn * std::cos(a), rn * std::sin(a)});
    }
  ReducerSearch search;
  search.origin = {3.8, 0, 0};  // detection's end of the large pipe, short of the fitting
  search.large_radius = large;
  search.small_radius = small;
  search.length = h;
  search.from = -0.05;
  search.to = 0.35;
  const auto start = FindReducerStart(search, points);
  ASSERT_TRUE(start.has_value());
  EXPECT_NEAR(*start, 0.2, 0.002);
  // Too few points: no placement.
  search.min_points = points.size() + 1;
  EXPECT_FALSE(FindReducerStart(search, points).has_value());
}

// A flange pair's rim seen at range spreads along the axis by mixed pixels at its silhouettes:
// a 90 mm band for a 57 mm pair is still a rim (a 0.5 m band is not: see above).
TEST(FlangeSearch, APairsBandWidenedByMixedPixelsIsARim) {
  RimSearch search;
  search.length = 10;
  search.rim_radius = 0.17145;
  search.thickness = 0.0284;
  const auto rims = FindRims(search, Ring(search.rim_radius, 4.955, 5.045, -1.5, 1.5, 40));
  ASSERT_EQ(rims.size(), 1u);
  EXPECT_NEAR(0.5 * (rims[0].from + rims[0].to), 5.0, 0.01);
}

}  // namespace
}  // namespace asbuilt
