// Joints of a pipe line that the stations barely see (auto_model.hpp, run_flanges.cpp): a flange
// pair shown by a few points of its faces in a stretch where the line's surface is hidden (split
// over two bins, or inside one detected cylinder), a shoe's face and one stray point that are no
// pair, a reducer hidden behind the pair it is bolted to, a hidden gap with no face that is the
// pipe going on, the family an ambiguous run's pair tells by its faces' outside diameter, and a
// pair whose rim and faces are seen placed by its faces.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "algorithms/model/construct/auto_model.hpp"
#include "algorithms/model/construct/flange_search.hpp"
#include "algorithms/model/construct/pipe_family.hpp"
#include "tests/algorithms/pipe_points.hpp"

namespace asbuilt {
namespace {

using testing::AddBand;
using testing::AddFace;
using testing::AlongX;
using testing::kBelow0;
using testing::kBelow1;
using testing::kPi;
using testing::PointAbout;
using testing::PointsInBoxOf;

constexpr double kZ = 7.14, kDeg = kPi / 180;

const StandardsCatalogue& Catalogue() {
  return **Standards();
}

PipeSize Nps(double od) {
  return *NearestPipe(Catalogue().asme_pipes, od, 1e-4);
}

AutoModelOptions NoSteel() {
  AutoModelOptions options;
  options.steel = false;
  return options;
}

// The pipes' ends along x, sorted.
std::vector<double> PipeEnds(const AutoModel& model) {
  std::vector<double> ends;
  for (const Feature& f : model.features)
    if (const auto* pipe = std::get_if<PipeFeature>(&f.geometry)) {
      ends.push_back(std::min(pipe->start[0], pipe->end[0]));
      ends.push_back(std::max(pipe->start[0], pipe->end[0]));
    }
  std::sort(ends.begin(), ends.end());
  return ends;
}

TEST(FlangeSearch, AFewPointFaceSplitOverTwoBinsIsOnePairAndAShoesFaceWithAStrayPointIsNone) {
  // An NPS 3 line (pipe 44.45 mm, flange rim 95.25 mm, 24 mm thick), seen up to x = 0.25 and
  // hidden past it; the pair's near face at x = 0.3 in 6 points over 185°, two of them 1.5 mm
  // before the bins' edge at 0.3 and four 1.5 mm after it (the rack's line 9 at x = 24).
  const double r = 0.04445, rim = 0.09525, th = 0.024;
  std::vector<Vec3> points;
  AddBand(points, r, 0, 0.25, kBelow0, kBelow1, 0.01, 0);
  const double before[] = {-178, 43}, after[] = {-175, -169, 47, 53};
  for (double a : before)
    points.push_back(PointAbout(0.2985, 0.07, a * kDeg, 0));
  for (double a : after)
    points.push_back(PointAbout(0.3015, 0.08, a * kDeg, 0));
  FaceSearch search;
  search.length = 0.5;
  search.reach = 0.05;
  search.pipe_radius = r;
  search.rim_radius = rim;
  search.thickness = th;
  search.min_points = 5;
  search.min_coverage = 2.4;
  search.tie_after = true;
  EXPECT_TRUE(FindFlangeFaces(search, points).empty());  // bins: 2 and 4 points, under 5 each
  search.few_points = true;
  const auto pairs = FindFlangeFaces(search, points);
  ASSERT_EQ(pairs.size(), 1u);
  EXPECT_NEAR(0.5 * (pairs[0].from + pairs[0].to), 0.3 + th, 0.004);
  // A shoe's end face at x = 0.1 over 67° below the pipe and one stray point 170° round from it
  // 16 mm before: 187° together, 67° with the stray one left out.
  std::vector<Vec3> shoe;
  AddBand(shoe, r, 0, 0.05, kBelow0, kBelow1, 0.01, 0);
  AddBand(shoe, r, 0.2, 0.5, kBelow0, kBelow1, 0.01, 0);
  std::vector<double> angles;
  for (int i = 0; i < 11; ++i) {
    angles.push_back((-118 + 6.7 * i) * kDeg);
    shoe.push_back(PointAbout(0.1, 0.06 + 0.003 * i, angles.back(), 0));
  }
  angles.push_back(121.8 * kDeg);
  shoe.push_back(PointAbout(0.084, 0.052, angles.back(), 0));
  std::vector<double> copy = angles;
  EXPECT_GT(AngularCoverage(copy), search.min_coverage);
  EXPECT_LT(CoverageLeavingOneOut(angles), 1.2);
  EXPECT_TRUE(FindFlangeFaces(search, shoe).empty());
}

TEST(ModelAuto, OneCylinderAcrossAHiddenFlangePairIsCutWhereAFewPointsShowItsFace) {
  // Detection fitted one NPS 3 cylinder from 20 to 28 across the pair at x = 24 (mixed pixels
  // between the faces); the pipe's surface is hidden from 23.9 to 24.45 (a shoe under the pair,
  // the flanges), its near face shown by 6 points over 180°, the shoe's end face at 23.9 by 60°.
  const FlangeSize flange = *FlangeFor(Catalogue(), Nps(0.0889));
  const double th = flange.thickness, r = 0.04445, rim = 0.5 * flange.outer_diameter;
  std::vector<Vec3> points;
  AddBand(points, r, 20, 23.9, kBelow0, kBelow1, 0.01, kZ);
  AddBand(points, r, 24.45, 28, kBelow0, kBelow1, 0.01, kZ);
  AddFace(points, 23.9, r + 0.01, rim, -2.1, -1.05, kZ);
  for (int i = 0; i < 6; ++i)
    points.push_back(PointAbout(24 - th, r + 0.02 + 0.005 * i, -kPi + kPi * i / 5, kZ));
  const std::vector<ModelInputPrimitive> in = {AlongX(1, 20, 28, 0.0889, kZ)};
  const AutoModel model =
      ModelPipingAutomatically(in, Catalogue(), NoSteel(), PointsInBoxOf(points));
  ASSERT_EQ(model.counts.flanges, 2u);
  for (const Feature& f : model.features)
    if (const auto* fl = std::get_if<FlangeFeature>(&f.geometry)) {
      EXPECT_NEAR(fl->face[0], 24.0, 0.006);
    }
  const auto ends = PipeEnds(model);
  ASSERT_EQ(ends.size(), 4u);
  EXPECT_NEAR(ends[1], 24 - th, 0.006);
  EXPECT_NEAR(ends[2], 24 + th, 0.006);
}

TEST(ModelAuto, AReducerHiddenBehindAFlangePairIsBoltedToItsFarFaceConcentricOrEccentric) {
  // An NPS 12 line to a pair at x = 24 (its rims seen), then an NPS 12 × 10 reducer whose cone
  // the pair hides from every station, then NPS 10, its points from 24.435 on (the rack's line 7).
  const PipeSize nps12 = Nps(0.3239);
  const PipeSize nps10 = Nps(0.2731);
  const FlangeSize flange = *FlangeFor(Catalogue(), nps12);
  const double h = FittingFor(Catalogue(), nps12)->reducer_length, th = flange.thickness;
  for (const double offset : {0.0, -0.5 * (nps12.outer_diameter - nps10.outer_diameter)}) {
    std::vector<Vec3> points;
    AddBand(points, 0.5 * nps12.outer_diameter, 10, 24 - th, kBelow0, kBelow1, 0.01, kZ);
    AddBand(points, 0.5 * flange.outer_diameter, 24 - th, 24 + th, -kPi, kPi, 0.005, kZ);
    AddBand(points, 0.5 * nps10.outer_diameter, 24.435, 30, kBelow0, kBelow1, 0.01, kZ + offset);
    const std::vector<ModelInputPrimitive> in = {
        AlongX(1, 10, 23.95, nps12.outer_diameter, kZ),
        AlongX(2, 24.435, 30, nps10.outer_diameter, kZ, offset)};
    const AutoModel model =
        ModelPipingAutomatically(in, Catalogue(), NoSteel(), PointsInBoxOf(points));
    EXPECT_EQ(model.counts.flanges, 2u) << offset;
    ASSERT_EQ(model.counts.reducers, 1u) << offset;
    for (const Feature& f : model.features) {
      if (const auto* reducer = std::get_if<ReducerFeature>(&f.geometry)) {
        EXPECT_NEAR(reducer->start[0], 24 + th, 0.002);
        EXPECT_NEAR(reducer->end[0], 24 + th + h, 0.002);
        EXPECT_EQ(f.standard.schedule, offset == 0 ? "concentric" : "eccentric");
        EXPECT_EQ(f.connections.size(), 2u);  // to the flange and to the NPS 10 pipe
      }
      if (const auto* pipe = std::get_if<PipeFeature>(&f.geometry);
          pipe && f.standard.size == nps10.name) {
        EXPECT_NEAR(std::min(pipe->start[0], pipe->end[0]), 24 + th + h, 0.002);
      }
    }
  }
}

TEST(ModelAuto, TwoEndsOfOneLineFacingAcrossAHiddenGapWithNoFaceAreOnePipe) {
  // Two NPS 3 pieces detected 3.1 m apart (not one run); the points go on to 23.9 and from 24.45,
  // the 0.55 m between hidden behind a shoe (its end face over 60° below) and the beam under it.
  const FlangeSize flange = *FlangeFor(Catalogue(), Nps(0.0889));
  const double r = 0.04445;
  std::vector<Vec3> points;
  AddBand(points, r, 20, 23.9, kBelow0, kBelow1, 0.01, kZ);
  AddBand(points, r, 24.45, 30, kBelow0, kBelow1, 0.01, kZ);
  AddFace(points, 23.9, r + 0.01, 0.5 * flange.outer_diameter, -2.1, -1.05, kZ);
  const std::vector<ModelInputPrimitive> in = {AlongX(1, 20, 23.5, 0.0889, kZ),
                                               AlongX(2, 26.6, 30, 0.0889, kZ)};
  const AutoModel model =
      ModelPipingAutomatically(in, Catalogue(), NoSteel(), PointsInBoxOf(points));
  EXPECT_EQ(model.counts.flanges, 0u);
  EXPECT_EQ(model.counts.gaps_closed, 1u);
  ASSERT_EQ(model.counts.pipes, 1u);
  const auto ends = PipeEnds(model);
  EXPECT_NEAR(ends.front(), 20, 0.01);
  EXPECT_NEAR(ends.back(), 30, 0.01);
  for (const Feature& f : model.features)
    if (std::holds_alternative<PipeFeature>(f.geometry)) {
      EXPECT_EQ(f.sources.size(), 2u);
    }
}

TEST(ModelAuto, AnAmbiguousRunsPairSeenByItsFacesTakesTheFamilyOfTheirOutsideDiameter) {
  // An 89.0 mm run (NPS 3 88.9, 80A 89.1) with a pair at x = 5 seen only by its near face (the
  // rim edge on: 15 points, under the rim test's 20), its points out to the flange's edge: 80A
  // 10K 185 mm or NPS 3 class 150 190.5 mm across.
  const PipeSize nps3 = Nps(0.0889);
  const PipeSize a80 = *NearestPipe(Catalogue().jis_pipes, 0.0891, 1e-4);
  const double r = 0.04448;
  for (const PipeSize& size : {a80, nps3}) {
    const FlangeSize flange = *FlangeFor(Catalogue(), size);
    const double face = 5 - flange.thickness, edge = 0.5 * flange.outer_diameter;
    std::vector<Vec3> points;
    AddBand(points, r, 0, face, kBelow0, kBelow1, 0.01, kZ);
    AddBand(points, r, 5 + flange.thickness + 0.4, 10, kBelow0, kBelow1, 0.01, kZ);
    AddFace(points, face, r + 0.01, edge - 0.008, -kPi, 0.6 * kPi, kZ);
    AddBand(points, edge - 0.0015, face, face, -kPi, 0.6 * kPi, 0.03, kZ);
    const std::vector<ModelInputPrimitive> in = {AlongX(1, 0, 10, 0.08895, kZ)};
    const AutoModel model =
        ModelPipingAutomatically(in, Catalogue(), NoSteel(), PointsInBoxOf(points));
    EXPECT_EQ(model.counts.flanges, 2u) << size.name;
    EXPECT_TRUE(model.ambiguous.empty()) << size.name;
    for (const Feature& f : model.features) {
      if (std::holds_alternative<PipeFeature>(f.geometry)) {
        EXPECT_EQ(f.standard.size, size.name);
      }
      if (std::holds_alternative<FlangeFeature>(f.geometry)) {
        EXPECT_EQ(f.standard.standard, flange.standard);
      }
    }
  }
}

TEST(ModelAuto, APairWhoseRimAndBothFacesAreSeenIsPlacedByItsFacesAndThePipeGoesOnPastIt) {
  // An NPS 10 run detected to 23.99 (into the pair's near flange: mixed pixels); the pair at
  // x = 24 (30.2 mm each) shows half its rims, a few points a cell behind the far rim (mixed
  // pixels: the band 30 mm longer) and both faces, seen from a station along the line; past it
  // the pipe's points from 24.3 on, detected no farther.
  const PipeSize nps10 = Nps(0.2731);
  const FlangeSize flange = *FlangeFor(Catalogue(), nps10);
  const double th = flange.thickness, r = 0.5 * nps10.outer_diameter;
  const double rim = 0.5 * flange.outer_diameter;
  std::vector<Vec3> points;
  AddBand(points, r, 18, 24 - th, kBelow0, kBelow1, 0.01, kZ);
  AddBand(points, rim, 24 - th, 24 + th, -kPi, 0, 0.012, kZ);  // the half seen
  for (int i = 0; i < 6; ++i)  // the mixed pixels: a few points a cell behind the far rim
    points.push_back(PointAbout(24 + th + 0.005 + 0.005 * i, rim, -2.0 + 0.1 * i, kZ));
  AddFace(points, 24 - th, r + 0.01, rim - 0.01, -kPi, 0.6 * kPi, kZ);
  AddFace(points, 24 + th + 0.002, r + 0.01, rim - 0.01, -kPi, 0.6 * kPi, kZ);  // 2 mm of noise
  AddBand(points, r, 24.3, 26, kBelow0, kBelow1, 0.01, kZ);
  const std::vector<ModelInputPrimitive> in = {AlongX(1, 18, 23.99, nps10.outer_diameter, kZ)};
  const AutoModel model =
      ModelPipingAutomatically(in, Catalogue(), NoSteel(), PointsInBoxOf(points));
  ASSERT_EQ(model.counts.flanges, 2u);
  for (const Feature& f : model.features)
    if (const auto* fl = std::get_if<FlangeFeature>(&f.geometry)) {
      EXPECT_NEAR(fl->face[0], 24.0, 0.003);     // the band's middle: 24.015
      EXPECT_EQ(fl->kind, FlangeKind::kSlipOn);  // not a blind flange: the pipe goes on
    }
}

}  // namespace
}  // namespace asbuilt
