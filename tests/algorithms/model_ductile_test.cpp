// Ductile-iron water pipe (AWWA C151) beside steel: a cylinder fitted to points of a 6 in.
// ductile-iron pipe (175.26 mm) is modelled as that, not left unexplained (the nearest steel
// sizes, NPS 6 168.3 mm and NPS 8 219.1 mm, are 7 and 44 mm off), while a steel NPS 6 stays
// steel; the family's tables, flanges, names and next sizes.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "algorithms/model/construct/auto_model.hpp"
#include "algorithms/model/construct/construct.hpp"
#include "algorithms/snap_fit.hpp"
#include "algorithms/standards.hpp"
#include "tests/algorithms/pipe_points.hpp"

namespace asbuilt {
namespace {

const StandardsCatalogue& Catalogue() {
  return **Standards();
}

// A cylinder detection would give for a pipe of outside diameter `od` along x from 0 to 3 m,
// 4 m in front of the scanner: fitted (radius free) to 4,000 points of its near half, 1.5 mm
// range noise.
ModelInputPrimitive FittedPipe(double od, std::uint32_t label, std::uint64_t seed) {
  const double r = od / 2;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0, 0.0015);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Vec3> points, normals;
  while (points.size() < 4000) {
    const double t = 2 * std::numbers::pi * unit(rng), x = 3 * unit(rng);
    const Vec3 n{0, std::cos(t), std::sin(t)};
    if (n[1] > -0.2) continue;  // the side facing the scanner at y = 0
    const double e = noise(rng);
    points.push_back({x, 4 + (r + e) * n[1], 1 + (r + e) * n[2]});
    normals.push_back(n);
  }
  const auto fit = FitSnappedCylinder(points, normals, {PipeFamily::kDuctile, 0.003});
  EXPECT_TRUE(fit.ok()) << fit.status().ToString();
  ModelInputPrimitive p;
  p.scan_id = 0;
  p.label = label;
  p.surface = fit->free.primitive;
  p.points = points.size();
  double lo = INFINITY, hi = -INFINITY;
  for (const Vec3& q : points) {
    const double s = (q[0] - p.surface.axis_point[0]) * p.surface.axis_dir[0] +
                     (q[1] - p.surface.axis_point[1]) * p.surface.axis_dir[1] +
                     (q[2] - p.surface.axis_point[2]) * p.surface.axis_dir[2];
    lo = std::min(lo, s), hi = std::max(hi, s);
  }
  p.axial_min = lo;
  p.axial_max = hi;
  return p;
}

TEST(DuctileIron, TheCatalogueHoldsAwwaC151OutsideDiametersAndPressureClassWalls) {
  const auto pipes = Catalogue().Pipes(PipeFamily::kDuctile);
  ASSERT_EQ(pipes.size(), 11u);  // 3, 4, 6, 8, 10, 12, 14, 16, 18, 20, 24 in.
  const auto six = FindPipe(Catalogue(), "AWWA C151", "6 in");
  ASSERT_TRUE(six);
  EXPECT_DOUBLE_EQ(six->outer_diameter, 0.17526);  // 6.90 in.
  EXPECT_DOUBLE_EQ(six->wall_thickness, 0.00635);  // 0.25 in., pressure class 350
  EXPECT_EQ(six->dn, 150);
  const auto eight = NextPipeSize(Catalogue(), *six, +1);
  ASSERT_TRUE(eight);
  EXPECT_EQ(eight->name, "8 in");
  EXPECT_DOUBLE_EQ(eight->outer_diameter, 0.22987);  // 9.05 in.
  EXPECT_EQ(NextPipeSize(Catalogue(), pipes.back(), +1), std::nullopt);
  EXPECT_EQ(pipes.back().name, "24 in");
  EXPECT_EQ(FamilyOf(*six), PipeFamily::kDuctile);
  EXPECT_EQ(*ParsePipeFamily("ductile"), PipeFamily::kDuctile);
  EXPECT_EQ(*ParsePipeFamily("awwa"), PipeFamily::kDuctile);
  EXPECT_STREQ(PipeFamilyName(PipeFamily::kDuctile), "ductile");
  // Its flange is AWWA C115's (ASME B16.1 class 125 drilling: 11.00 in. by 1.00 in.), and its
  // pipe that size; steel's buttwelding fittings are not ductile iron's: none is offered.
  const auto flange = FlangeFor(Catalogue(), *six);
  ASSERT_TRUE(flange);
  EXPECT_EQ(flange->standard, "AWWA C115");
  EXPECT_EQ(flange->rating, "125");
  EXPECT_DOUBLE_EQ(flange->outer_diameter, 0.2794);
  EXPECT_DOUBLE_EQ(flange->thickness, 0.0254);
  const auto flanged = PipeOfFlange(Catalogue(), *flange);
  ASSERT_TRUE(flanged);
  EXPECT_EQ(flanged->name, "6 in");
  EXPECT_EQ(flanged->standard, "AWWA C151");
  EXPECT_FALSE(FittingFor(Catalogue(), *six));
  // A malformed row names its file and line.
  StandardsCatalogue parsed;
  const Status bad = ParseStandardsTable("pipe_awwa_c151.csv", "# c\n6,150,x,6.35\n", parsed);
  EXPECT_EQ(bad.code(), StatusCode::kCorruption);
  EXPECT_NE(bad.message().find("pipe_awwa_c151.csv:2"), std::string::npos) << bad.message();
}

TEST(DuctileIron, ACylinderOf175MillimetresSnapsToDuctileSixInchAndSteelNps6StaysSteel) {
  const std::vector<ModelInputPrimitive> in = {FittedPipe(0.17526, 1, 7),
                                               FittedPipe(0.168275, 2, 8)};
  // Two parallel lines 0.5 m apart: move the steel one so that they stay two runs.
  std::vector<ModelInputPrimitive> moved = in;
  moved[1].surface.axis_point[2] += 0.5;
  const AutoModel model = ModelPipingAutomatically(moved, Catalogue(), {});
  EXPECT_TRUE(model.unexplained.empty());
  ASSERT_EQ(model.counts.pipes, 2u);
  int ductile = 0, steel = 0;
  for (const Feature& f : model.features) {
    if (!std::holds_alternative<PipeFeature>(f.geometry)) continue;
    const auto& pipe = std::get<PipeFeature>(f.geometry);
    ASSERT_EQ(f.sources.size(), 1u);
    if (f.sources[0].primitive_label == 1) {
      ++ductile;
      EXPECT_EQ(f.standard.standard, "AWWA C151");
      EXPECT_EQ(f.standard.size, "6 in");
      EXPECT_EQ(f.standard.schedule, "PC 350");
      EXPECT_DOUBLE_EQ(pipe.outer_diameter, 0.17526);
    } else {
      ++steel;
      EXPECT_EQ(f.standard.standard, "ASME B36.10M");
      EXPECT_EQ(f.standard.size, "NPS 6");
      EXPECT_DOUBLE_EQ(pipe.outer_diameter, 0.168275);
    }
  }
  EXPECT_EQ(ductile, 1);
  EXPECT_EQ(steel, 1);
  // The snapped fit of the ductile-iron family takes the radius exactly.
  const auto snapped = SnapPipeDiameter(Catalogue(), 2 * in[0].surface.radius, 0.003);
  ASSERT_TRUE(snapped.ok()) << snapped.status().ToString();
  EXPECT_EQ(snapped->name, "6 in");
}

// Two 8 in. ductile-iron pipes whose axes meet at a right angle 0.3 m past both ends: steel's
// would take an ASME B16.9 elbow; ductile iron's bends (AWWA C110/C153) are not in the catalogue,
// so none is made and the joint is said, naming the fittings it lacks.
TEST(DuctileIron, AnElbowOfDuctileIronPipeIsSaidNotMadeWithSteelDimensions) {
  auto cylinder = [](std::uint32_t label, Vec3 a, Vec3 b, double od) {
    return testing::CylinderBetween(0, label, a, b, od, 5000);
  };
  for (const double od : {0.22987, 0.219075}) {  // ductile 8 in., steel NPS 8
    SCOPED_TRACE(od);
    const std::vector<ModelInputPrimitive> in = {cylinder(1, {0, 0, 3}, {3, 0, 3}, od),
                                                 cylinder(2, {3.3, 0, 2.7}, {3.3, 0, 0}, od)};
    const AutoModel model = ModelPipingAutomatically(in, Catalogue(), {});
    EXPECT_EQ(model.counts.pipes, 2u);
    if (od == 0.219075) {
      EXPECT_EQ(model.counts.elbows, 1u);
      EXPECT_TRUE(model.unexplained.empty());
      continue;
    }
    EXPECT_EQ(model.counts.elbows, 0u);
    ASSERT_EQ(model.unexplained.size(), 1u);
    EXPECT_EQ(model.unexplained[0].type, "elbow");
    EXPECT_NE(model.unexplained[0].why.find("no ductile-iron fittings (AWWA C110/C153)"),
              std::string::npos)
        << model.unexplained[0].why;
  }
}

}  // namespace
}  // namespace asbuilt
