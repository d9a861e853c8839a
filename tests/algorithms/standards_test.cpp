// The standards catalogue (algorithms/standards/) and snapping cylinder fits to it.
#include "algorithms/standards.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "algorithms/snap_fit.hpp"

namespace asbuilt {
namespace {

TEST(Standards, CatalogueHoldsTheTabulatedSizesInMetres) {
  auto catalogue = Standards();
  ASSERT_TRUE(catalogue.ok()) << catalogue.status().ToString();
  const StandardsCatalogue& c = **catalogue;
  EXPECT_EQ(c.asme_pipes.size(), 20u);
  EXPECT_EQ(c.jis_pipes.size(), 21u);
  auto nps8 = NearestPipe(c.Pipes(PipeFamily::kAsme), 0.2191, 0.001);
  ASSERT_TRUE(nps8);
  EXPECT_EQ(nps8->name, "NPS 8");
  EXPECT_NEAR(nps8->outer_diameter, 0.219075, 1e-9);
  EXPECT_NEAR(nps8->wall_thickness, 0.008179, 1e-9);
  auto a150 = NearestPipe(c.Pipes(PipeFamily::kJis), 0.1650, 0.001);
  ASSERT_TRUE(a150);
  EXPECT_EQ(a150->name, "150A");
  EXPECT_EQ(a150->standard, "JIS G 3452");
  EXPECT_FALSE(NearestPipe(c.Pipes(PipeFamily::kAsme), 0.200, 0.003));  // between sizes
  ASSERT_FALSE(c.fittings.empty());
  bool found = false;
  for (const FittingSize& f : c.fittings)
    if (f.name == "NPS 8") {
      found = true;
      EXPECT_NEAR(f.elbow_long_radius, 1.5 * 8 * 0.0254, 1e-6);  // long radius = 1.5 D
      EXPECT_NEAR(f.elbow_short_radius, 1.0 * 8 * 0.0254, 1e-6);
    }
  EXPECT_TRUE(found);
  std::size_t jis_flanges = 0;
  for (const FlangeSize& f : c.flanges)
    jis_flanges += f.standard == "JIS B 2220" && f.rating == "10K";
  EXPECT_GT(jis_flanges, 5u);
}

TEST(Standards, SquareBarsOfJisG3191AreSectionsWithoutWebOrFlange) {
  const StandardsCatalogue& c = **Standards();
  const auto bar = FindSection(c, "SQ 80");
  ASSERT_TRUE(bar.has_value());
  EXPECT_EQ(bar->standard, "JIS G 3191");
  EXPECT_EQ(bar->shape, SectionShape::kBar);
  EXPECT_DOUBLE_EQ(bar->depth, 0.08);
  EXPECT_DOUBLE_EQ(bar->width, 0.08);
  EXPECT_EQ(bar->web_thickness, 0);
  StandardsCatalogue parsed;
  EXPECT_TRUE(
      ParseStandardsTable("steel_sections.csv", "JIS G 3191,bar,SQ 25,25,25,-,-\n", parsed).ok());
  ASSERT_EQ(parsed.sections.size(), 1u);
  EXPECT_DOUBLE_EQ(parsed.sections[0].depth, 0.025);
  // A bar given a web thickness is a table mistake, named.
  const Status status =
      ParseStandardsTable("steel_sections.csv", "JIS G 3191,bar,SQ 25,25,25,3,-\n", parsed);
  EXPECT_EQ(status.code(), StatusCode::kCorruption);
  EXPECT_NE(status.message().find("steel_sections.csv:1"), std::string::npos) << status.message();
}

TEST(Standards, RoundBarsOfJisG3191AreSolidSectionsOfTheirDiameter) {
  const StandardsCatalogue& c = **Standards();
  const auto bar = FindSection(c, "RB 36");
  ASSERT_TRUE(bar.has_value());
  EXPECT_EQ(bar->standard, "JIS G 3191");
  EXPECT_EQ(bar->shape, SectionShape::kRound);
  EXPECT_DOUBLE_EQ(bar->depth, 0.036);
  EXPECT_DOUBLE_EQ(bar->width, 0.036);
  EXPECT_EQ(bar->web_thickness, 0);
  std::size_t rounds = 0;
  for (const SteelSection& s : c.sections)
    rounds += s.shape == SectionShape::kRound;
  EXPECT_GT(rounds, 30u);
  // A round bar whose two sizes differ is no round bar: a table mistake, named.
  StandardsCatalogue parsed;
  const Status status =
      ParseStandardsTable("steel_sections.csv", "JIS G 3191,round,RB 25,25,24,-,-\n", parsed);
  EXPECT_EQ(status.code(), StatusCode::kCorruption);
  EXPECT_NE(status.message().find("steel_sections.csv:1: a round bar's depth and width"),
            std::string::npos)
      << status.message();
}

TEST(Standards, MalformedTableNamesFileAndLine) {
  StandardsCatalogue c;
  const Status status =
      ParseStandardsTable("pipe_jis_g3452.csv", "# header\n15A,21.7,2.8\n20A,x,2.8\n", c);
  EXPECT_EQ(status.code(), StatusCode::kCorruption);
  EXPECT_NE(status.message().find("pipe_jis_g3452.csv:3"), std::string::npos) << status.message();
  EXPECT_FALSE(ParseStandardsTable("pipe_jis_g3452.csv", "15A,21.7\n", c).ok());
  EXPECT_FALSE(ParseStandardsTable("unknown.csv", "", c).ok());
  EXPECT_EQ(ParsePipeFamily("iso").status().code(), StatusCode::kInvalidArgument);
}

TEST(SnapFit, NoisyPipeSnapsToItsStandardSizeAndKeepsBothFits) {
  // NPS 6 (168.275 mm OD), half seen from 4 m, 1.5 mm noise.
  const double r = 0.168275 / 2;
  std::mt19937_64 rng(4);
  std::normal_distribution<double> noise(0, 0.0015);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<Vec3> points, normals;
  while (points.size() < 3000) {
    const double t = std::numbers::pi * unit(rng) + std::numbers::pi / 2, x = 3 * unit(rng);
    const Vec3 n{0, std::cos(t), std::sin(t)};  // facing −y (the scanner at y = 0 side)
    if (n[1] > -0.2) continue;
    const double e = noise(rng);
    points.push_back({x, 4 + (r + e) * n[1], 1 + (r + e) * n[2]});
    normals.push_back(n);
  }
  auto snapped = FitSnappedCylinder(points, normals, {PipeFamily::kAsme, 0.003});
  ASSERT_TRUE(snapped.ok()) << snapped.status().ToString();
  ASSERT_TRUE(snapped->standard);
  EXPECT_EQ(snapped->standard->name, "NPS 6");
  ASSERT_TRUE(snapped->snapped);
  EXPECT_DOUBLE_EQ(snapped->snapped->primitive.radius, r);
  EXPECT_NE(snapped->free.primitive.radius, r);
  // Against JIS sizes the nearest is 150A (165.2 mm), 3 mm off: refused at 1 mm of tolerance,
  // taken at 4 mm.
  auto strict = FitSnappedCylinder(points, normals, {PipeFamily::kJis, 0.001});
  ASSERT_TRUE(strict.ok());
  EXPECT_FALSE(strict->standard);
  EXPECT_FALSE(strict->snapped);
  auto loose = FitSnappedCylinder(points, normals, {PipeFamily::kJis, 0.004});
  ASSERT_TRUE(loose.ok() && loose->standard);
  EXPECT_EQ(loose->standard->name, "150A");
}

}  // namespace
}  // namespace asbuilt
