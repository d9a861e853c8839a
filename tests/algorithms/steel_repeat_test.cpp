// Bars copied by the frame's pitch where the points hold them (algorithms/model/construct/
// steel_repeat.hpp): a brace found in one bay is found again in the bay whose brace detection
// gave no plane, placed by its points; a copy into air or onto a wall is no member.
#include "algorithms/model/construct/steel_repeat.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "algorithms/vec3_eigen.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

Feature Steel(SteelFeature geometry, std::string size) {
  Feature f;
  f.geometry = geometry;
  f.standard = {size.starts_with("SQ") ? "JIS G 3191" : "JIS G 3192", size, ""};
  return f;
}

// Two columns of a bent 6 m apart along x (and one across at y = −3), and the rising diagonal
// brace of the bay between the first two at y = 3.3.
std::vector<Feature> Frame() {
  const SteelFeature column{{0, 3, 0}, {0, 3, 8}, {1, 0, 0}, SectionKind::kH,
                            0.3,       0.3,       0.01,      0.015};
  std::vector<Feature> members;
  for (const V& at : {V(0, 0, 0), V(6, 0, 0), V(0, -6, 0)}) {
    SteelFeature c = column;
    c.start = A(E(c.start) + at);
    c.end = A(E(c.end) + at);
    members.push_back(Steel(c, "H 300x300x10x15"));
  }
  const V a(0.2, 3.3, 0.2), b(5.8, 3.3, 3.7);
  members.push_back(
      Steel(SteelFeature{A(a), A(b), {0, 1, 0}, SectionKind::kBar, 0.08, 0.08}, "SQ 80"));
  return members;
}

// What a station at (10, 0, 1.6) sees of the same brace 6 m on (moved across by `dy`): its broad
// face at y = 3.26 + dy and its lower narrow face, every 2 cm along, sparse across.
std::vector<Vec3> NextBay(double dy) {
  std::vector<Vec3> points;
  const V a(6.2, 3.3 + dy, 0.2), b(11.8, 3.3 + dy, 3.7), d = (b - a).normalized();
  const V across = d.cross(V::UnitY());  // in the x–z plane, pointing down
  for (double t = 0; t <= (b - a).norm(); t += 0.02) {
    for (int k = 0; k <= 4; ++k)
      points.push_back(A(V(a + t * d - 0.04 * V::UnitY() + (0.02 * k - 0.04) * across)));
    for (int k = 0; k <= 3; ++k)
      points.push_back(A(V(a + t * d + 0.04 * across + (0.02 * k - 0.03) * V::UnitY())));
  }
  return points;
}

PointsInBox Query(const std::vector<Vec3>& points) {
  return [&points](const Vec3& lo, const Vec3& hi) {
    std::vector<Vec3> out;
    for (const Vec3& p : points)
      if (p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1] && p[2] >= lo[2] &&
          p[2] <= hi[2])
        out.push_back(p);
    return out;
  };
}

TEST(SteelRepeat, FindsABraceInTheNextBayByTheColumnsPitchPlacedByItsPoints) {
  // The next bay's brace 5 mm off the columns' pitch across (y = 3.305): placed by its points.
  const std::vector<Vec3> points = NextBay(0.005);
  const std::vector<Feature> members = Frame();
  const SteelRepeatResult found = FindRepeatedBars(members, {}, Query(points));
  // Shifts between the columns: ±(6, 0), ±(0, 6), ±(6, 6): six hypotheses, one holds.
  EXPECT_EQ(found.hypotheses, 6u);
  ASSERT_EQ(found.members.size(), 1u);
  const Feature& f = found.members[0];
  EXPECT_EQ(f.standard.size, "SQ 80");
  EXPECT_TRUE(f.sources.empty());  // a query that knows no scans names none
  const auto& bar = std::get<SteelFeature>(f.geometry);
  EXPECT_EQ(bar.kind, SectionKind::kBar);
  EXPECT_NEAR(bar.start[0], 6.2, 0.02);
  EXPECT_NEAR(bar.start[1], 3.305, 0.002);
  EXPECT_NEAR(bar.start[2], 0.2, 0.02);
  EXPECT_NEAR(bar.end[0], 11.8, 0.02);
  EXPECT_NEAR(bar.end[2], 3.7, 0.02);
}

TEST(SteelRepeat, ACopyIntoAirOrOntoAWallOrWhereAMemberStandsIsNoMember) {
  std::vector<Vec3> points;
  for (double x = 6; x <= 12; x += 0.02)  // a wall where the brace's face would be
    for (double z = 0; z <= 4; z += 0.02)
      points.push_back({x, 3.26, z});
  std::vector<Feature> members = Frame();
  EXPECT_TRUE(FindRepeatedBars(members, {}, Query(points)).members.empty());
  // The next bay's brace already found: not tested again.
  const std::vector<Vec3> next = NextBay(0);
  members.push_back(Steel(
      SteelFeature{{6.2, 3.3, 0.2}, {11.8, 3.3, 3.7}, {0, 1, 0}, SectionKind::kBar, 0.08, 0.08},
      "SQ 80"));
  const SteelRepeatResult again = FindRepeatedBars(members, {}, Query(next));
  EXPECT_TRUE(again.members.empty());
  // Each bar by each of six shifts, less the two copies onto the other bar.
  EXPECT_EQ(again.hypotheses, 10u);
}

TEST(SteelRepeat, ACopyNamesTheScansOfItsPointsAsItsSourcesAndLeavesFlaggedPointsOut) {
  // The next bay's brace seen by scans 4 (the first half of its points) and 9 (the rest), and
  // mixed pixels strung 2 cm off its broad face, flagged.
  const std::vector<Vec3> seen = NextBay(0.005);
  FlaggedPoints all;
  for (std::size_t i = 0; i < seen.size(); ++i) {
    all.points.push_back(seen[i]);
    all.flags.push_back(0);
    all.scans.push_back(i < seen.size() / 2 ? 4 : 9);
  }
  for (double x = 6.3; x <= 11.7; x += 0.01) {
    all.points.push_back({x, 3.305 - 0.06, 0.2 + (x - 6.2) * 3.5 / 5.6});
    all.flags.push_back(kFlagMixedPixel);
    all.scans.push_back(4);
  }
  const FlaggedPointsInBox query = [&all](const Vec3& lo, const Vec3& hi) {
    FlaggedPoints out;
    for (std::size_t i = 0; i < all.points.size(); ++i) {
      const Vec3& p = all.points[i];
      if (p[0] < lo[0] || p[0] > hi[0] || p[1] < lo[1] || p[1] > hi[1] || p[2] < lo[2] ||
          p[2] > hi[2])
        continue;
      out.points.push_back(p);
      out.flags.push_back(all.flags[i]);
      out.scans.push_back(all.scans[i]);
    }
    return out;
  };
  const SteelRepeatResult found = FindRepeatedBars(Frame(), {}, query);
  ASSERT_EQ(found.members.size(), 1u);
  EXPECT_GE(found.flagged_left_out, 500u);  // the ~540 veil points
  const auto& sources = found.members[0].sources;
  ASSERT_EQ(sources.size(), 2u);
  EXPECT_EQ(sources[0].scan_id, 4u);
  EXPECT_EQ(sources[1].scan_id, 9u);
  for (const FeatureSource& s : sources) {
    EXPECT_EQ(s.primitive_label, 0u);  // placed by points, no detected surface
    EXPECT_GT(s.points, 1000u);
  }
  EXPECT_LE(sources[0].points + sources[1].points, seen.size());
  const auto& bar = std::get<SteelFeature>(found.members[0].geometry);
  EXPECT_NEAR(bar.start[1], 3.305, 0.002);
}

}  // namespace
}  // namespace asbuilt
