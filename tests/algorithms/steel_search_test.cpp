// Steel sections from points: the template fit of a cross-section profile to the catalogue
// (section_fit.hpp) and the members found from planes and the points around them
// (steel_search.hpp), on synthetic members seen from one side.
#include "algorithms/model/construct/steel_search.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

#include "algorithms/model/construct/auto_model.hpp"
#include "algorithms/model/construct/section_fit.hpp"
#include "algorithms/model/construct/steel_frame.hpp"
#include "algorithms/vec3_eigen.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

const StandardsCatalogue& Catalogue() {
  return *Standards().value();
}

const SteelSection& Section(const std::string& designation) {
  static std::vector<SteelSection> kept;
  kept.push_back(*FindSection(Catalogue(), designation));
  return kept.back();
}

// Points every `step` along the edges of a section's outline (in (side, up) about its centre)
// whose outward normals face `towards` (a direction in (side, up)): what a station on that side
// sees of it. `noise` metres across each edge.
std::vector<Point2> VisibleOutline(const SteelSection& s, const Point2& towards, double step,
                                   double noise, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0, noise);
  const auto outline =
      SteelSectionOutline(KindOf(s.shape), s.depth, s.width, s.web_thickness, s.flange_thickness);
  std::vector<Point2> out;
  for (std::size_t i = 0; i < outline.size(); ++i) {
    const Point2 a = outline[i], b = outline[(i + 1) % outline.size()];
    const double dx = b[0] - a[0], dy = b[1] - a[1], length = std::hypot(dx, dy);
    const Point2 normal = {dy / length, -dx / length};  // outward: the outline is counter-clockwise
    if (normal[0] * towards[0] + normal[1] * towards[1] <= 0.05) continue;
    for (double u = 0.5 * step; u < length; u += step) {
      const double e = gauss(rng);
      out.push_back(
          {a[0] + dx * u / length + e * normal[0], a[1] + dy * u / length + e * normal[1]});
    }
  }
  return out;
}

// The profile in the fit's (s, r) frame of a section whose up is +r and side is −s (up turned
// +90° in (s, r) is (−1, 0)), centred at `centre`.
std::vector<Point2> InFrame(const std::vector<Point2>& local, const Point2& centre) {
  std::vector<Point2> out;
  for (const Point2& p : local)
    out.push_back({centre[0] - p[0], centre[1] + p[1]});
  return out;
}

TEST(SectionFit, SnapsAOneSidedHProfileToItsStandardSectionUpAndPlace) {
  // H 300×300 and ASTM W12x65 (307 × 305) differ by 7 and 5 mm: the outline tells them apart.
  for (const char* name : {"H 300x300x10x15", "W12x65", "H 250x125x6x9", "H 200x200x8x12"}) {
    const SteelSection& section = Section(name);
    const auto profile =
        InFrame(VisibleOutline(section, {-0.6, -0.8}, 0.004, 0.0008, 7), {0.02, -0.03});
    const auto fit = FitSection(profile, Catalogue(), {});
    ASSERT_TRUE(fit.has_value()) << name;
    EXPECT_EQ(fit->section.designation, name);
    EXPECT_NEAR(std::abs(fit->up[1]), 1, 1e-12) << name;  // up along r
    EXPECT_NEAR(fit->centre[0], 0.02, 0.0015) << name;
    EXPECT_NEAR(fit->centre[1], -0.03, 0.0015) << name;
    EXPECT_GT(fit->explained, 0.95) << name;
  }
}

TEST(SectionFit, SizesAColumnSeenOnBothFlangesThroughTheirNoise) {
  // A column between two stations: each sees one flange's outer face (the web hides behind the
  // flanges), from 15 m (σ 2 mm): the faces' quantiles span 307 mm for 300 of steel, and
  // H 300×300 must still be tried (a 2τ slack refused it for W12x65 or H 390×300).
  const SteelSection& section = Section("H 300x300x10x15");
  auto profile = VisibleOutline(section, {0, 1}, 0.003, 0.002, 5);
  const auto far = VisibleOutline(section, {0, -1}, 0.003, 0.002, 6);
  profile.insert(profile.end(), far.begin(), far.end());
  const auto fit = FitSection(InFrame(profile, {0.15, 2.5}), Catalogue(), {});
  ASSERT_TRUE(fit.has_value());
  EXPECT_EQ(fit->section.designation, "H 300x300x10x15");
  EXPECT_NEAR(std::abs(fit->up[1]), 1, 1e-12);
  EXPECT_NEAR(fit->centre[0], 0.15, 0.003);  // along the faces: where their points end
  EXPECT_NEAR(fit->centre[1], 2.5, 0.0015);
}

TEST(SectionFit, TellsChannelsAndAnglesAndRefusesWhatNoSectionSpans) {
  for (const char* name : {"[ 150x75x6.5x10", "L 75x75x9", "L 100x100x10"}) {
    const SteelSection& section = Section(name);
    // Seen from the open side and across: the inner faces and the leg tips.
    const auto profile =
        InFrame(VisibleOutline(section, {-0.7, 0.7}, 0.003, 0.0008, 3), {0.1, 0.2});
    const auto fit = FitSection(profile, Catalogue(), {});
    ASSERT_TRUE(fit.has_value()) << name;
    EXPECT_EQ(fit->section.designation, name);
    EXPECT_GT(fit->explained, 0.95) << name;
  }
  // A flat plate 12 mm thick (no section is so shallow) and a 0.8 m box (none is so large).
  std::vector<Point2> plate, box;
  for (double u = -0.1; u <= 0.1; u += 0.003) {
    plate.push_back({0, u});
    plate.push_back({-0.012, u});
  }
  for (double u = -0.4; u <= 0.4; u += 0.003) {
    box.push_back({0, u});
    box.push_back({u, -0.4});
  }
  EXPECT_FALSE(FitSection(plate, Catalogue(), {}).has_value());
  EXPECT_FALSE(FitSection(box, Catalogue(), {}).has_value());
}

TEST(SectionFit, SizesASquareBarSeenOnTwoFacesByItsSideNotALargerBarOrAnAngle) {
  // The rack's 80 mm braces as a station sees them: two faces, an L of points with the mixed
  // pixels at the far edges a few millimetres out, which a larger bar or an angle on the corner
  // explains as well unless a face seen is a face seen whole.
  std::vector<Point2> profile;
  for (double u = 0; u <= 0.084; u += 0.003) {
    const double e = 0.0008 * std::sin(977 * u);
    profile.push_back({e, u});          // the broad face, its far edge 4 mm out
    profile.push_back({-u * 0.95, e});  // the narrow face across it
  }
  const auto fit = FitSection(profile, Catalogue(), {});
  ASSERT_TRUE(fit.has_value());
  EXPECT_EQ(fit->section.designation, "SQ 80");
  EXPECT_EQ(fit->section.standard, "JIS G 3191");
  EXPECT_GT(fit->explained, 0.9);
}

// World points of an H 200×200 beam along x from 0 to 4 at y = 0, z = 3 (up z) as a station at
// (2, −3, 1) sees it, a pipe beside it (NPS 8 at y = 0.62) and a floor; with the planes detection
// finds on the beam (its bottom face and its web's side) and the floor.
struct BeamScene {
  std::vector<Vec3> points;
  std::vector<ModelInputPrimitive> planes;
};

BeamScene MakeBeamScene() {
  BeamScene scene;
  const SteelSection& section = Section("H 200x200x8x12");
  // (side, up) = (−y, z); the station is towards −y and −z: (side, up) direction (0.8, −0.6).
  const auto profile = VisibleOutline(section, {0.8, -0.6}, 0.005, 0.0008, 11);
  for (double x = 0; x <= 4; x += 0.01)
    for (const Point2& p : profile)
      scene.points.push_back({x, -p[0], 3 + p[1]});
  for (double x = -1; x <= 5; x += 0.01)
    for (double a = 0; a < 2 * std::acos(-1.0); a += 0.05)
      scene.points.push_back({x, 0.62 + 0.1095 * std::cos(a), 3 + 0.1095 * std::sin(a)});
  for (double x = -2; x <= 6; x += 0.05)
    for (double y = -3; y <= 3; y += 0.05)
      scene.points.push_back({x, y, 0});
  auto plane = [&](Vec3 normal, double offset, Vec3 lo, Vec3 hi, std::uint32_t label) {
    ModelInputPrimitive p;
    p.scan_id = 0;
    p.label = label;
    p.surface.type = PrimitiveType::kPlane;
    p.surface.normal = normal;
    p.surface.offset = offset;
    p.points = 20000;
    p.pieces.push_back({lo, hi, 20000});
    scene.planes.push_back(p);
  };
  plane({0, 0, -1}, 2.9, {0, -0.1, 2.9}, {4, 0.1, 2.9}, 1);            // bottom face, z = 2.9
  plane({0, -1, 0}, -0.004, {0, -0.004, 2.91}, {4, -0.004, 3.09}, 2);  // web side, y = −0.004
  plane({0, 0, 1}, 0, {-2, -3, 0}, {6, 3, 0}, 3);                      // the floor
  return scene;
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

TEST(SteelSearch, FindsAnHBeamFromItsPlanesSizedAndCutAtItsSeenExtentAndNothingOnThePipe) {
  const BeamScene scene = MakeBeamScene();
  const SteelSearchResult found =
      FindSteelMembers(scene.planes, Catalogue(), {}, Query(scene.points));
  ASSERT_EQ(found.members.size(), 1u);
  const Feature& f = found.members[0];
  EXPECT_EQ(f.standard.standard, "JIS G 3192");
  EXPECT_EQ(f.standard.size, "H 200x200x8x12");
  const auto& steel = std::get<SteelFeature>(f.geometry);
  EXPECT_EQ(steel.kind, SectionKind::kH);
  EXPECT_DOUBLE_EQ(steel.depth, 0.2);
  EXPECT_DOUBLE_EQ(steel.flange_thickness, 0.012);
  const V a = E(steel.start), b = E(steel.end);
  EXPECT_NEAR(std::min(a.x(), b.x()), 0, 0.02);
  EXPECT_NEAR(std::max(a.x(), b.x()), 4, 0.02);
  for (const V& p : {a, b}) {
    EXPECT_NEAR(p.y(), 0, 0.002);
    EXPECT_NEAR(p.z(), 3, 0.002);
  }
  EXPECT_NEAR(std::abs(E(steel.up).z()), 1, 1e-6);
  ASSERT_FALSE(f.sources.empty());
  EXPECT_TRUE(f.sources[0].primitive_label == 1 || f.sources[0].primitive_label == 2);
  // Without points there is no search.
  EXPECT_TRUE(FindSteelMembers(scene.planes, Catalogue(), {}, PointsInBox{}).members.empty());
}

TEST(SteelSearch, CarriesAMemberAlongAFarStationsSparseViewWhereTheNearOneIsHidden) {
  // An H 200×200 along x from 0 to 6: the near station sees it (and detection its planes) up to
  // x = 3 only, where a pipe in front hides it; a far station sees the same faces on to x = 6 at
  // a twentieth of the density. The member is the whole 6 m, and ends there.
  const SteelSection& section = Section("H 200x200x8x12");
  const auto near = VisibleOutline(section, {0.8, -0.6}, 0.005, 0.0008, 11);
  const auto far = VisibleOutline(section, {0.8, -0.6}, 0.02, 0.0008, 12);
  BeamScene scene = MakeBeamScene();
  scene.points.clear();
  for (double x = 0; x <= 3; x += 0.01)
    for (const Point2& p : near)
      scene.points.push_back({x, -p[0], 3 + p[1]});
  for (double x = 3.025; x <= 6; x += 0.05)
    for (const Point2& p : far)
      scene.points.push_back({x, -p[0], 3 + p[1]});
  for (ModelInputPrimitive& plane : scene.planes)
    if (plane.label != 3) plane.pieces[0].box_max[0] = 3;
  const SteelSearchResult found =
      FindSteelMembers(scene.planes, Catalogue(), {}, Query(scene.points));
  ASSERT_EQ(found.members.size(), 1u);
  EXPECT_EQ(found.members[0].standard.size, "H 200x200x8x12");
  const auto& steel = std::get<SteelFeature>(found.members[0].geometry);
  EXPECT_NEAR(std::min(steel.start[0], steel.end[0]), 0, 0.02);
  EXPECT_NEAR(std::max(steel.start[0], steel.end[0]), 6, 0.05);
}

TEST(ModelAuto, MakesSteelMembersFromPlanesWhenGivenPoints) {
  const BeamScene scene = MakeBeamScene();
  const AutoModel model =
      ModelPipingAutomatically(scene.planes, Catalogue(), {}, Query(scene.points));
  EXPECT_EQ(model.counts.steel, 1u);
  ASSERT_EQ(model.features.size(), 1u);
  EXPECT_EQ(model.features[0].name, "steel H 200x200x8x12 #1");
  AutoModelOptions no_steel;
  no_steel.steel = false;
  EXPECT_TRUE(ModelPipingAutomatically(scene.planes, Catalogue(), no_steel, Query(scene.points))
                  .features.empty());
}

// A cylinder fitted to the beam's faces whose diameter snaps to a ductile-iron size (230 mm:
// AWWA C151 8 in., where NPS 8 is 219 mm; the rack's H 300 column came out a 282 mm cylinder,
// ductile 10 in.) lies inside the member found: it is no pipe, and is said; the same cylinder
// clear of the beam stays a ductile-iron pipe.
TEST(ModelAuto, ADuctileSizedCylinderInsideASteelMemberIsNoPipeAndIsSaid) {
  BeamScene scene = MakeBeamScene();
  ModelInputPrimitive cylinder;
  cylinder.scan_id = 0;
  cylinder.label = 9;
  cylinder.surface.type = PrimitiveType::kCylinder;
  cylinder.surface.axis_point = {0, 0, 3};
  cylinder.surface.axis_dir = {1, 0, 0};
  cylinder.surface.radius = 0.11494;
  cylinder.axial_min = 0.2;
  cylinder.axial_max = 3.8;
  cylinder.points = 3000;
  scene.planes.push_back(cylinder);
  const AutoModel inside =
      ModelPipingAutomatically(scene.planes, Catalogue(), {}, Query(scene.points));
  EXPECT_EQ(inside.counts.steel, 1u);
  EXPECT_EQ(inside.counts.pipes, 0u);
  for (const Feature& f : inside.features)
    EXPECT_FALSE(f.standard.standard.starts_with("AWWA")) << f.name;
  const auto said = std::find_if(inside.unexplained.begin(), inside.unexplained.end(),
                                 [](const UnexplainedPrimitive& u) { return u.label == 9; });
  ASSERT_NE(said, inside.unexplained.end());
  EXPECT_NE(said->why.find("inside steel member H 200x200x8x12"), std::string::npos) << said->why;

  scene.planes.back().surface.axis_point = {0, 2, 1.5};  // clear of the beam, the pipe and floor
  const AutoModel clear =
      ModelPipingAutomatically(scene.planes, Catalogue(), {}, Query(scene.points));
  EXPECT_EQ(clear.counts.steel, 1u);
  ASSERT_EQ(clear.counts.pipes, 1u);
  const auto pipe = std::find_if(
      clear.features.begin(), clear.features.end(),
      [](const Feature& f) { return std::holds_alternative<PipeFeature>(f.geometry); });
  ASSERT_NE(pipe, clear.features.end());
  EXPECT_EQ(pipe->standard.standard, "AWWA C151");
  EXPECT_EQ(pipe->standard.size, "8 in");
}

// The beam scene's veils: at each silhouette edge of the beam as the station at (2, −3, 1) sees it
// (the profile's points of least and most angle about the station), mixed pixels strung behind
// the edge along the beam, 3 to 60 cm past it, every centimetre along the beam.
std::vector<Vec3> Veils(const std::vector<Vec3>& beam) {
  const V station(2, -3, 1);
  auto angle = [&](const Vec3& p) { return std::atan2(p[2] - station.z(), p[1] - station.y()); };
  std::vector<Vec3> veil;
  for (int edge = 0; edge < 2; ++edge) {
    Vec3 at = beam[0];
    for (const Vec3& p : beam)
      if (p[0] == beam[0][0] && (edge == 0 ? angle(p) < angle(at) : angle(p) > angle(at))) at = p;
    const V e = E(at), d = (V(0, e.y(), e.z()) - V(0, station.y(), station.z())).normalized();
    for (double x = 0; x <= 4; x += 0.01)
      for (const double behind : {0.03, 0.08, 0.15, 0.3, 0.6})
        veil.push_back(A(V(V(x, e.y(), e.z()) + behind * d)));
  }
  return veil;
}

TEST(SteelSearch, MixedPixelsFlaggedBehindABeamsEdgesAreLeftOutAndCounted) {
  BeamScene scene = MakeBeamScene();
  std::vector<Vec3> beam;
  for (const Vec3& p : scene.points)
    if (std::abs(p[1]) <= 0.1 && std::abs(p[2] - 3) <= 0.1) beam.push_back(p);
  const std::vector<Vec3> veil = Veils(beam);
  FlaggedPoints all{scene.points, std::vector<std::uint8_t>(scene.points.size(), 0), {}};
  for (const Vec3& p : veil) {
    all.points.push_back(p);
    all.flags.push_back(kFlagMixedPixel);
  }
  const FlaggedPointsInBox flagged = [&all](const Vec3& lo, const Vec3& hi) {
    FlaggedPoints out;
    for (std::size_t i = 0; i < all.points.size(); ++i) {
      const Vec3& p = all.points[i];
      if (p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1] && p[2] >= lo[2] &&
          p[2] <= hi[2]) {
        out.points.push_back(p);
        out.flags.push_back(all.flags[i]);
      }
    }
    return out;
  };
  const SteelSearchResult found = FindSteelMembers(scene.planes, Catalogue(), {}, flagged);
  EXPECT_GT(found.flagged_left_out, veil.size());  // every veil point, in several queries
  ASSERT_EQ(found.members.size(), 1u);
  EXPECT_EQ(found.members[0].standard.size, "H 200x200x8x12");
  const auto& steel = std::get<SteelFeature>(found.members[0].geometry);
  for (const Vec3& p : {steel.start, steel.end}) {
    EXPECT_NEAR(p[1], 0, 0.002);
    EXPECT_NEAR(p[2], 3, 0.002);
  }
  // The same points unflagged: the veils inside the section and past its edges spoil the fit.
  const SteelSearchResult unflagged =
      FindSteelMembers(scene.planes, Catalogue(), {}, Query(all.points));
  EXPECT_EQ(unflagged.flagged_left_out, 0u);
  bool as_well = unflagged.members.size() == 1;
  for (const Feature& f : unflagged.members) {
    const auto& s = std::get<SteelFeature>(f.geometry);
    as_well = as_well && f.standard.size == "H 200x200x8x12" && std::abs(s.start[1]) <= 0.002 &&
              std::abs(s.start[2] - 3) <= 0.002;
  }
  EXPECT_FALSE(as_well) << unflagged.members.size() << " members";
}

}  // namespace
// The X-brace scene below: the points (two bars' seen faces, the floor every 5 cm, and finer, 1 cm,
// along the bay's foot where a station 3.3 m away sees it) and the planes detection finds.
static void XBraceScene(std::vector<Vec3>& points, std::vector<ModelInputPrimitive>& planes) {
  const V station(6, 0, 1.6);
  struct Bar {
    V a, b;
  };
  const Bar bars[2] = {{{0.2, 3.3, 0.2}, {5.8, 3.3, 3.7}}, {{0.2, 3.3, 3.7}, {5.8, 3.3, 0.2}}};
  for (const Bar& bar : bars) {
    const V d = (bar.b - bar.a).normalized(), across = d.cross(V::UnitY());  // in the x–z plane
    const double length = (bar.b - bar.a).norm();
    const V towards = across.dot(station - 0.5 * (bar.a + bar.b)) > 0 ? across : V(-across);
    for (double t = 0; t <= length; t += 0.01) {
      const V c = bar.a + t * d;
      for (int k = 0; k <= 11; ++k)  // the broad face, towards the station
        points.push_back(A(V(c - 0.04 * V::UnitY() + (0.08 * k / 11 - 0.04) * across)));
      for (int k = 0; k <= 4; ++k)  // the narrow face the station sees, sparse
        points.push_back(A(V(c + 0.04 * towards + (0.02 * k - 0.04) * V::UnitY())));
    }
  }
  for (double x = -2; x <= 8; x += 0.05)  // the floor
    for (double y = 0; y <= 5; y += 0.05)
      points.push_back({x, y, 0});
  ModelInputPrimitive face;
  face.surface.type = PrimitiveType::kPlane;
  face.surface.normal = {0, -1, 0};
  face.surface.offset = 3.26;
  face.label = 1;
  face.points = 9000;
  face.pieces.push_back({{0.16, 3.26, 0.16}, {5.84, 3.26, 3.74}, 9000});
  ModelInputPrimitive floor;
  floor.surface.type = PrimitiveType::kPlane;
  floor.surface.normal = {0, 0, 1};
  floor.label = 2;
  floor.points = 20000;
  floor.pieces.push_back({{-2, 0, 0}, {8, 5, 0}, 20000});
  planes = {face, floor};
  for (const double foot : {0.2, 5.8})  // the floor about the bars' feet, as a station near sees it
    for (double x = foot - 1; x <= foot + 1; x += 0.01)
      for (double y = 3.2; y <= 3.4; y += 0.01)
        points.push_back({x, y, 0});
}

// Three parallel H-beams along x at z = 3 (y = 0, 1.5, 3) as a station beside and below sees
// them, with the planes detection finds on each (its bottom face and its web's side); `sections`
// gives each beam's outline (a section whose dimensions may lie between two standard ones).
BeamScene MakeParallelBeams(const std::vector<SteelSection>& sections) {
  BeamScene scene;
  std::uint32_t label = 1;
  for (std::size_t k = 0; k < sections.size(); ++k) {
    const SteelSection& section = sections[k];
    const double y0 = 1.5 * double(k);
    const auto profile = VisibleOutline(section, {0.8, -0.6}, 0.005, 0.0008, 11 + k);
    for (double x = 0; x <= 4; x += 0.01)
      for (const Point2& p : profile)
        scene.points.push_back({x, y0 - p[0], 3 + p[1]});
    auto plane = [&](Vec3 normal, double offset, Vec3 lo, Vec3 hi) {
      ModelInputPrimitive p;
      p.scan_id = 0;
      p.label = label++;
      p.surface.type = PrimitiveType::kPlane;
      p.surface.normal = normal;
      p.surface.offset = offset;
      p.points = 20000;
      p.pieces.push_back({lo, hi, 20000});
      scene.planes.push_back(p);
    };
    const double bottom = 3 - 0.5 * section.depth, web = y0 - 0.5 * section.web_thickness;
    plane({0, 0, -1}, bottom, {0, y0 - 0.12, bottom}, {4, y0 + 0.12, bottom});
    plane({0, -1, 0}, web, {0, web, bottom + 0.02}, {4, web, 3 + 0.5 * section.depth - 0.02});
  }
  return scene;
}

TEST(SteelSearch, ANearTieBetweenSectionsIsBrokenByTheFramesOtherMembers) {
  // The noisy rack's bent 8 beam, seen from below beside a station, fitted W10x49 (253 × 254 mm)
  // 0.0065 above H 250×250, the other bent beams' section: here a beam whose outline lies
  // between the two, nearer W10x49, beside two plain H 250×250 beams along the same direction.
  SteelSection between = Section("H 250x250x9x14");
  between.depth = 0.25205;
  between.width = 0.25205;
  between.web_thickness = 0.0088;
  between.flange_thickness = 0.01412;
  const SteelSection& h250 = Section("H 250x250x9x14");
  // Alone, the template fit ranks W10x49 first, H 250×250 within the tie margin.
  const auto alone = MakeParallelBeams({between});
  const SteelSearchResult single =
      FindSteelMembers(alone.planes, Catalogue(), {}, Query(alone.points));
  ASSERT_EQ(single.members.size(), 1u);
  EXPECT_EQ(single.members[0].standard.size, "W10x49");
  const auto scene = MakeParallelBeams({h250, h250, between});
  const SteelSearchResult found =
      FindSteelMembers(scene.planes, Catalogue(), {}, Query(scene.points));
  ASSERT_EQ(found.members.size(), 3u);
  for (const Feature& f : found.members) {
    EXPECT_EQ(f.standard.size, "H 250x250x9x14");
    const auto& steel = std::get<SteelFeature>(f.geometry);
    const V a = E(steel.start), b = E(steel.end);
    EXPECT_NEAR(a.z(), 3, 0.003);
    EXPECT_NEAR(std::abs(a.x() - b.x()), 4, 0.03);
  }
}

TEST(SteelSearch, AColumnOffItsRowIsShiftedOntoTheLineItsMatesShare) {
  // The rack's y− columns every 6 m, their section's up along x rotated 0.02° about the axis
  // (the fit's frame: 9 mm over 30 m across the row), one 11 mm off the line (bent 2's, its
  // flange edges cut short by the silhouettes), one 40 mm off (no row of its reach) and a beam.
  std::vector<Feature> features;
  auto column = [&](double x, double y, const char* size) {
    SteelFeature s;
    s.start = {x, y, 0};
    s.end = {x, y, 8};
    s.up = {std::cos(0.0003), std::sin(0.0003), 0};
    Feature f;
    f.geometry = s;
    f.standard.size = size;
    features.push_back(f);
  };
  for (int k = 0; k < 8; ++k)
    column(6.0 * k, -3 + 0.0003 * 6.0 * k + (k == 2 ? 0.011 : 0) + (k == 5 ? 0.04 : 0),
           k == 7 ? "H 200x200x8x12" : "H 300x300x10x15");
  std::vector<FrameMember> frame;
  for (const Feature& f : features)
    frame.push_back({&f, 1, false});
  const Vec3 shift = RowShift(frame, 2, 0.02);
  EXPECT_NEAR(shift[1], -0.011 * std::cos(0.0003), 2e-4);
  EXPECT_NEAR(shift[0], 0.011 * std::sin(0.0003), 2e-4);
  EXPECT_NEAR(shift[2], 0, 1e-12);
  for (const std::size_t k : {0u, 1u, 3u, 5u, 7u}) {
    const Vec3 none = RowShift(frame, k, 0.02);
    EXPECT_LT(std::hypot(none[0], none[1], none[2]), 1e-12) << k;
  }
  // A weak member has no row; and frame-mates vote, the member's own views not.
  frame[2].weak = true;
  const Vec3 weak = RowShift(frame, 2, 0.02);
  EXPECT_EQ(std::hypot(weak[0], weak[1], weak[2]), 0);
  const std::vector<SectionVote> votes = FrameVotes(frame, 0);
  EXPECT_EQ(votes.size(), 6u);  // 1, 3–7 (2 is weak)
}

// An X-brace of two 80 mm square bars on the diagonals of a 5.6 × 3.5 m bay at y = 3.3, seen from
// a station at (6, 0, 1.6): their broad faces (y = 3.26) are one plane piece spanning both ways,
// their narrow faces a few sparse points, no plane. The rising bar is found whole from that one
// plane, sized, and not cut where the other crosses it.
TEST(SteelSearch, FindsADiagonalBarOfAnXBraceFromItsOnePlaneWholeAcrossTheOther) {
  std::vector<Vec3> points;
  std::vector<ModelInputPrimitive> planes;
  XBraceScene(points, planes);
  const SteelSearchResult found = FindSteelMembers(planes, Catalogue(), {}, Query(points));
  // The rising bar, whole and sized: the falling one crosses its face and is not a cut of it.
  int whole = 0;
  for (const Feature& f : found.members) {
    const auto& steel = std::get<SteelFeature>(f.geometry);
    const V a = E(steel.start), b = E(steel.end);
    if (f.standard.size != "SQ 80" ||
        std::abs((b - a).normalized().dot(V(5.6, 0, 3.5).normalized())) < 0.999)
      continue;
    ++whole;
    EXPECT_EQ(steel.kind, SectionKind::kBar);
    EXPECT_NEAR((b - a).norm(), std::hypot(5.6, 3.5), 0.05);
    EXPECT_NEAR(a.y(), 3.3, 0.003);
    EXPECT_NEAR(std::min(a.x(), b.x()), 0.2, 0.05);
    EXPECT_NEAR(std::max(a.x(), b.x()), 5.8, 0.05);
  }
  EXPECT_EQ(whole, 1);
  // Both diagonals are found (the falling one is sized L 90x90x10 here: left, see the README).
  EXPECT_GE(found.members.size(), 2u);
}
// The falling bar's foot (x = 5.8, z = 0.2) stands 0.2 m over the floor: its axis meets the floor
// 0.38 m on, where the floor's points cross the bar's outline over a few centimetres after a gap
// with none. The bar ends at its foot, not on the floor (it ran 0.45 m past it on the rack).
TEST(SteelSearch, ADiagonalEndsAtItsFootNotOnTheFloorPastIt) {
  std::vector<Vec3> points;
  std::vector<ModelInputPrimitive> planes;
  XBraceScene(points, planes);
  const SteelSearchResult found = FindSteelMembers(planes, Catalogue(), {}, Query(points));
  // Each bar's piece down to its foot (x = 0.2 rising, 5.8 falling; the falling one is sized L 90
  // here, so cut where the rising bar crosses it: the README's known case).
  int feet = 0;
  for (const Feature& f : found.members) {
    const auto& steel = std::get<SteelFeature>(f.geometry);
    const V a = E(steel.start), b = E(steel.end), low = a.z() < b.z() ? a : b;
    const bool rising = (b - a).normalized().dot(V(5.6, 0, 3.5).normalized()) > 0.999;
    const bool falling = (b - a).normalized().dot(V(5.6, 0, -3.5).normalized()) > 0.999;
    if (!rising && !falling) continue;
    if (low.z() > 1) continue;  // the falling bar's upper piece
    ++feet;
    EXPECT_NEAR(low.x(), rising ? 0.2 : 5.8, 0.03) << f.standard.size;
    EXPECT_NEAR(low.z(), 0.2, 0.03) << f.standard.size;
  }
  EXPECT_EQ(feet, 2);
}

}  // namespace asbuilt
