// Round bars among the detected cylinders (algorithms/model/construct/round_bar.hpp): a diameter
// only a JIS G 3191 round bar has is a bar, one a pipe has as nearly stays a pipe unless an end
// shows a solid face; and `model auto` makes such a cylinder a steel round bar, not a pipe.
#include "algorithms/model/construct/round_bar.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "algorithms/model/construct/auto_model.hpp"

namespace asbuilt {
namespace {

const StandardsCatalogue& Catalogue() {
  return **Standards();
}

// A detected cylinder along x from x0 to x1 at (y, z), diameter `d`.
ModelInputPrimitive Along(double x0, double x1, double y, double z, double d,
                          std::uint32_t label = 1) {
  ModelInputPrimitive p;
  p.label = label;
  p.surface.type = PrimitiveType::kCylinder;
  p.surface.axis_point = {x0, y, z};
  p.surface.axis_dir = {1, 0, 0};
  p.surface.radius = 0.5 * d;
  p.axial_min = 0;
  p.axial_max = x1 - x0;
  p.points = 4000;
  return p;
}

// The side of a cylinder along x (radius r, x0..x1 at y = z = 0) facing a station at −x, −y
// (half way round), every 5 mm.
std::vector<Vec3> Side(double x0, double x1, double r) {
  std::vector<Vec3> points;
  for (double x = x0; x <= x1; x += 0.005)
    for (double a = 0; a < std::numbers::pi; a += 0.005 / r)
      points.push_back({x, -r * std::sin(a), r * std::cos(a)});
  return points;
}

// The end face at x = x0 seen from −x: a solid disc (bar) or the pipe's wall ring and its bore
// (the inner wall, seen 0.1 m into the pipe on the far side).
void AddEnd(std::vector<Vec3>& points, double x0, double r, double wall) {
  for (double rho = wall > 0 ? r - wall : 0; rho <= r; rho += 0.002)
    for (double a = 0; a < 2 * std::numbers::pi; a += 0.004 / std::max(rho, 0.004))
      points.push_back({x0, rho * std::cos(a), rho * std::sin(a)});
  if (wall > 0)
    for (double x = x0 + 0.01; x <= x0 + 0.1; x += 0.005)
      for (double a = 0; a < std::numbers::pi; a += 0.004 / (r - wall))
        points.push_back({x, (r - wall) * std::sin(a), (r - wall) * std::cos(a)});
}

PointsInBox Query(const std::vector<Vec3>& points) {
  return [&points](const Vec3& lo, const Vec3& hi) {
    std::vector<Vec3> in;
    for (const Vec3& p : points)
      if (p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1] && p[2] >= lo[2] &&
          p[2] <= hi[2])
        in.push_back(p);
    return in;
  };
}

TEST(RoundBar, ADiameterOnlyABarHasIsABarAndAPipesIsAPipe) {
  // 36.4 mm: RB 36 (the nearest pipes are 33.4/34.0 and 42.2/42.7 mm), no points needed.
  const auto bar = RoundBarOf(Along(0, 3, 0, 0, 0.0364), Catalogue(), {}, {});
  ASSERT_TRUE(bar.has_value());
  EXPECT_EQ(bar->standard, "JIS G 3191");
  EXPECT_EQ(bar->designation, "RB 36");
  EXPECT_EQ(bar->shape, SectionShape::kRound);
  EXPECT_DOUBLE_EQ(bar->depth, 0.036);
  // NPS 4 (114.3 mm) is beyond the catalogue's 100 mm bars; 48.3 mm (NPS 1½) is as near RB 48
  // (0.3 mm) as its own pipe, and with no points to show an end it stays a pipe.
  EXPECT_FALSE(RoundBarOf(Along(0, 3, 0, 0, 0.1143), Catalogue(), {}, {}).has_value());
  EXPECT_FALSE(RoundBarOf(Along(0, 3, 0, 0, 0.0483), Catalogue(), {}, {}).has_value());
  // 41 mm: 1 mm from RB 42, 1.2 mm from NPS 1¼ (42.2): within the margin, a pipe's.
  EXPECT_FALSE(RoundBarOf(Along(0, 3, 0, 0, 0.041), Catalogue(), {}, {}).has_value());
  // Thicker than any bar of the catalogue (100 mm).
  EXPECT_FALSE(RoundBarOf(Along(0, 3, 0, 0, 0.2), Catalogue(), {}, {}).has_value());
}

TEST(RoundBar, WhereABarAndAPipeShareADiameterASolidEndFaceMakesItABar) {
  // 60.2 mm: RB 60, or 50A / NPS 2 (60.5 / 60.3 mm). The side alone cannot tell.
  const double r = 0.0301;
  const ModelInputPrimitive cylinder = Along(0, 2, 0, 0, 2 * r);
  std::vector<Vec3> bar = Side(0, 2, r), pipe = bar;
  AddEnd(bar, 0, r, 0);        // a bar's end: a solid disc
  AddEnd(pipe, 0, r, 0.0039);  // 50A SGP: a 3.9 mm wall ring and the bore
  EXPECT_FALSE(RoundBarOf(cylinder, Catalogue(), {}, Query(Side(0, 2, r))).has_value());
  const auto solid = RoundBarOf(cylinder, Catalogue(), {}, Query(bar));
  ASSERT_TRUE(solid.has_value());
  EXPECT_EQ(solid->designation, "RB 60");
  EXPECT_FALSE(RoundBarOf(cylinder, Catalogue(), {}, Query(pipe)).has_value());
}

TEST(ModelAuto, AThinCylinderThatIsSolidSteelIsARoundBarNotAPipe) {
  // A 36 mm bar beside an NPS 4 pipe; a 60 mm cylinder with a solid end face; one with its bore.
  std::vector<Vec3> points = Side(0, 2, 0.0301);
  AddEnd(points, 0, 0.0301, 0);
  std::vector<ModelInputPrimitive> in = {Along(0, 4, 1, 3, 0.0362, 1), Along(0, 4, 2, 3, 0.1143, 2),
                                         Along(0, 2, 0, 0, 0.0602, 3),
                                         Along(0, 2, 5, 5, 0.0602, 4)};
  const AutoModel model = ModelPipingAutomatically(in, Catalogue(), {}, Query(points));
  EXPECT_EQ(model.counts.round_bars, 2u);
  EXPECT_EQ(model.counts.pipes, 2u);  // NPS 4 and the 60 mm cylinder seen without its end
  int bars = 0;
  for (const Feature& f : model.features) {
    const auto* steel = std::get_if<SteelFeature>(&f.geometry);
    if (!steel || steel->kind != SectionKind::kRoundBar) continue;
    ++bars;
    EXPECT_EQ(f.standard.standard, "JIS G 3191");
    EXPECT_TRUE(f.standard.size == "RB 36" || f.standard.size == "RB 60") << f.standard.size;
    EXPECT_EQ(steel->depth, steel->width);
    EXPECT_NEAR(std::hypot(steel->end[0] - steel->start[0], steel->end[1] - steel->start[1],
                           steel->end[2] - steel->start[2]),
                f.standard.size == "RB 36" ? 4.0 : 2.0, 1e-9);
    ASSERT_EQ(f.sources.size(), 1u);
    EXPECT_EQ(f.name.find("steel RB"), 0u) << f.name;
  }
  EXPECT_EQ(bars, 2);
}

}  // namespace
}  // namespace asbuilt
