#include "algorithms/model/solids/solid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace asbuilt {
namespace {

constexpr double kPi = std::numbers::pi;

Feature Make(std::uint64_t id, FeatureGeometry geometry, std::string name = "") {
  Feature feature;
  feature.id = id;
  feature.name = std::move(name);
  feature.geometry = std::move(geometry);
  return feature;
}

// The solid of `geometry`, valid, or a test failure.
Solid Build(FeatureGeometry geometry) {
  auto solid = MakeSolid(Make(1, std::move(geometry)));
  EXPECT_TRUE(solid.ok()) << solid.status().ToString();
  if (!solid.ok()) std::abort();
  EXPECT_TRUE(solid->Check().ok()) << solid->Check().ToString();
  return std::move(solid).value();
}

void ExpectVolume(const Solid& solid, double expected, double relative = 1e-7) {
  EXPECT_NEAR(solid.Volume(), expected, relative * expected);
}

void ExpectBounds(const Solid& solid, const Vec3& min, const Vec3& max, double tolerance = 1e-6) {
  const SolidBounds bounds = solid.Bounds();
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(bounds.min[k], min[k], tolerance) << "axis " << k;
    EXPECT_NEAR(bounds.max[k], max[k], tolerance) << "axis " << k;
  }
}

TEST(ModelSolid, PipeIsACylinder) {
  const Solid pipe = Build(PipeFeature{{1, 2, 3}, {1, 2, 7}, 0.2191, 0});
  ExpectVolume(pipe, kPi * 0.10955 * 0.10955 * 4);
  ExpectBounds(pipe, {1 - 0.10955, 2 - 0.10955, 3}, {1 + 0.10955, 2 + 0.10955, 7});
  EXPECT_EQ(pipe.SolidCount(), 1);
}

TEST(ModelSolid, HollowPipeIsAnAnnulus) {
  const Solid pipe = Build(PipeFeature{{0, 0, 0}, {3, 4, 0}, 0.2, 0.01});
  ExpectVolume(pipe, kPi * (0.1 * 0.1 - 0.09 * 0.09) * 5);
}

TEST(ModelSolid, ElbowIsATorusSector) {
  for (const double angle : {kPi / 4, kPi / 2, kPi}) {
    const Solid elbow = Build(ElbowFeature{{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.5, angle, 0.2});
    ExpectVolume(elbow, kPi * 0.1 * 0.1 * 0.5 * angle);  // Pappus: disc area × centroid path
  }
  // A 90° bend from the start port at (0.5, 0, 0) (axis along +y) to the end port at (0, 0.5, 0).
  const Solid elbow = Build(ElbowFeature{{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.5, kPi / 2, 0.2});
  ExpectBounds(elbow, {0, 0, -0.1}, {0.6, 0.6, 0.1});
}

TEST(ModelSolid, EqualTeeIsRunAndBranchLessTheirCommonPart) {
  const double r = 0.1, length = 1, branch = 0.4;
  const Solid tee =
      Build(TeeFeature{{0, 0, 0}, {length, 0, 0}, {0.5, 0, 0}, {0.5, branch, 0}, 2 * r, 2 * r});
  // The branch from the run's axis holds half of the Steinmetz bicylinder (16 r³ / 3).
  ExpectVolume(tee, kPi * r * r * length + kPi * r * r * branch - 8 * r * r * r / 3, 1e-6);
  ExpectBounds(tee, {0, -r, -r}, {length, branch, r});
}

// Automatic modelling places equal tees anywhere in the world frame, their axes computed (not
// round numbers): each must be a valid solid of the Steinmetz volume.
TEST(ModelSolid, EqualTeesAwayFromTheOriginAreValid) {
  const double r = 0.0841375, c = 0.1427;
  int placed = 0;
  for (double x = 3.1; x < 40; x += 2.37)
    for (double y : {-2.4001, -1.49997, 0.30003, 1.2}) {
      const double z = 4.184064 + 1e-5 * y;
      const Vec3 a{x - c, y, z}, b{x + c, y + 1e-7 * x, z}, o{x, y + 5e-8 * x, z};
      const Vec3 out{x + 1e-9, y + 5e-8 * x, z + c};
      const Solid tee = Build(TeeFeature{a, b, o, out, 2 * r, 2 * r});
      ExpectVolume(tee, kPi * r * r * 2 * c + kPi * r * r * c - 8 * r * r * r / 3, 1e-5);
      ++placed;
    }
  EXPECT_EQ(placed, 64);
  // One the pipe rack's automatic model made (its branch 10 µrad off the run's normal plane).
  const Solid rack = Build(TeeFeature{{14.856950829972744, -1.4999948740549098, 4.184127558099727},
                                      {15.142350829968601, -1.4999933916959347, 4.184127147960703},
                                      {14.999650829970673, -1.4999941328754223, 4.184127353030215},
                                      {14.999651035033017, -1.49999275274526, 4.326827353023393},
                                      0.168275,
                                      0.168275});
  const double rr = 0.168275 / 2;
  ExpectVolume(rack, kPi * rr * rr * (0.2854 + 0.1427) - 8 * rr * rr * rr / 3, 1e-4);
}

TEST(ModelSolid, ReducersAreFrustums) {
  const double r1 = 0.15, r2 = 0.1, h = 0.3;
  const double frustum = kPi * h / 3 * (r1 * r1 + r1 * r2 + r2 * r2);
  ExpectVolume(Build(ReducerFeature{{0, 0, 0}, {0, 0, h}, 2 * r1, 2 * r2}), frustum);
  // Eccentric: the small end shifted by r1 - r2 along +y, so the +y side is flat (Cavalieri: the
  // volume is the concentric one's).
  const Solid eccentric =
      Build(ReducerFeature{{0, 0, 0}, {0, 0, h}, 2 * r1, 2 * r2, {0, 1, 0}, r1 - r2});
  ExpectVolume(eccentric, frustum, 1e-6);
  ExpectBounds(eccentric, {-r1, -r1, 0}, {r1, r1, h});
}

TEST(ModelSolid, CapIsHalfAnEllipsoid) {
  for (const double height : {0.05, 0.1, 0.2}) {
    const Solid cap = Build(CapFeature{{0, 0, 0}, {1, 0, 0}, 0.2, height});
    ExpectVolume(cap, 2.0 / 3 * kPi * 0.1 * 0.1 * height, 1e-6);
    ExpectBounds(cap, {0, -0.1, -0.1}, {height, 0.1, 0.1});
  }
}

TEST(ModelSolid, FlangesAreDiscsLessTheBore) {
  const double ro = 0.2, rb = 0.11, t = 0.03, rh = 0.14, hub = 0.08;
  FlangeFeature slip_on{{0, 0, 0}, {0, 1, 0}, FlangeKind::kSlipOn, 2 * ro, t, 2 * rb};
  ExpectVolume(Build(slip_on), kPi * (ro * ro - rb * rb) * t);
  FlangeFeature weld_neck = slip_on;
  weld_neck.kind = FlangeKind::kWeldNeck;
  weld_neck.hub_diameter = 2 * rh;
  weld_neck.hub_length = hub;
  const Solid neck = Build(weld_neck);
  ExpectVolume(neck, kPi * (ro * ro - rb * rb) * t + kPi * (rh * rh - rb * rb) * hub);
  ExpectBounds(neck, {-ro, 0, -ro}, {ro, t + hub, ro});
  FlangeFeature blind = slip_on;
  blind.kind = FlangeKind::kBlind;
  ExpectVolume(Build(blind), kPi * ro * ro * t);
}

TEST(ModelSolid, SteelSectionsAreAreaTimesLength) {
  const double d = 0.3, b = 0.3, tw = 0.01, tf = 0.015, length = 6;
  const SteelFeature h{{0, 0, 0}, {length, 0, 0}, {0, 0, 1}, SectionKind::kH, d, b, tw, tf};
  const Solid h_beam = Build(h);
  ExpectVolume(h_beam, (2 * b * tf + (d - 2 * tf) * tw) * length);
  ExpectBounds(h_beam, {0, -b / 2, -d / 2}, {length, b / 2, d / 2});
  SteelFeature channel = h;
  channel.kind = SectionKind::kChannel;
  ExpectVolume(Build(channel), (2 * b * tf + (d - 2 * tf) * tw) * length);
  SteelFeature angle = h;
  angle.kind = SectionKind::kAngle;
  ExpectVolume(Build(angle), (d * tw + (b - tw) * tf) * length);
  SteelFeature bar = h;
  bar.kind = SectionKind::kBar;
  ExpectVolume(Build(bar), d * b * length);
}

void ExpectError(FeatureGeometry geometry, StatusCode code, const std::string& what);

// A JIS G 3191 round bar: a solid cylinder of its diameter (depth = width), not a hollow pipe.
TEST(ModelSolid, ARoundBarIsASolidCylinderOfItsDiameter) {
  const double d = 0.036, length = 4;
  const SteelFeature bar{{1, 2, 3}, {1, 2, 3 + length}, {1, 0, 0}, SectionKind::kRoundBar, d, d};
  const Solid solid = Build(bar);
  ExpectVolume(solid, kPi * d * d / 4 * length);
  ExpectBounds(solid, {1 - d / 2, 2 - d / 2, 3}, {1 + d / 2, 2 + d / 2, 3 + length});
  ExpectError(SteelFeature{{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, SectionKind::kRoundBar, 0.036, 0.04},
              StatusCode::kInvalidArgument, "depth and width are its diameter");
}

TEST(ModelSolid, BallAndBox) {
  ExpectVolume(Build(BallFeature{{1, 1, 1}, 0.25}), 4.0 / 3 * kPi * 0.25 * 0.25 * 0.25);
  const double s = std::sqrt(0.5);
  const Solid box = Build(BoxFeature{{5, 0, 0}, {s, s, 0}, {-s, s, 0}, {2, 1, 0.5}});
  ExpectVolume(box, 1.0);
  ExpectBounds(box, {5 - 1.5 * s, -1.5 * s, -0.25}, {5 + 1.5 * s, 1.5 * s, 0.25});
}

TEST(ModelSolid, PrismIsPolygonAreaTimesThickness) {
  // An L of area 3 on a tilted plane, swept 0.2 along its normal.
  const double s = std::sqrt(0.5);
  PrismFeature prism{
      {0, 0, 1}, {0, s, s}, {1, 0, 0}, {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 0.2};
  ExpectVolume(Build(prism), 3 * 0.2);
  std::reverse(prism.polygon.begin(), prism.polygon.end());  // clockwise makes the same solid
  ExpectVolume(Build(prism), 3 * 0.2);
}

std::vector<Feature> TwoBoxes(BooleanOp op) {
  std::vector<Feature> model = {Make(1, BoxFeature{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1}}),
                                Make(2, BoxFeature{{0.5, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1}}),
                                Make(3, BooleanFeature{op, {1, 2}}, "two boxes")};
  model[0].consumed_by = model[1].consumed_by = 3;
  return model;
}

TEST(ModelSolid, BooleansOfOverlappingBoxes) {
  for (const auto& [op, volume] :
       {std::pair{BooleanOp::kUnion, 1.5}, std::pair{BooleanOp::kDifference, 0.5},
        std::pair{BooleanOp::kIntersection, 0.5}}) {
    const auto model = TwoBoxes(op);
    auto solid = MakeSolid(model[2], model);
    ASSERT_TRUE(solid.ok()) << solid.status().ToString();
    EXPECT_TRUE(solid->Check().ok());
    ExpectVolume(*solid, volume, 1e-9);
  }
  // Nested: (box 1 ∪ box 2) − ball at the union's far end.
  auto model = TwoBoxes(BooleanOp::kUnion);
  model.push_back(Make(4, BallFeature{{1, 0, 0}, 0.25}));
  model.push_back(Make(5, BooleanFeature{BooleanOp::kDifference, {3, 4}}));
  auto nested = MakeSolid(model.back(), model);
  ASSERT_TRUE(nested.ok()) << nested.status().ToString();
  ExpectVolume(*nested, 1.5 - 0.5 * 4.0 / 3 * kPi * 0.25 * 0.25 * 0.25, 1e-6);
}

// `geometry`'s error: its code and that the message names feature 7 and `what`.
void ExpectError(FeatureGeometry geometry, StatusCode code, const std::string& what) {
  const auto solid = MakeSolid(Make(7, std::move(geometry), "bad part"));
  ASSERT_FALSE(solid.ok()) << "expected an error about " << what;
  EXPECT_EQ(solid.status().code(), code) << solid.status().ToString();
  EXPECT_NE(solid.status().message().find("feature 7 'bad part'"), std::string::npos)
      << solid.status().ToString();
  EXPECT_NE(solid.status().message().find(what), std::string::npos) << solid.status().ToString();
}

TEST(ModelSolid, DegenerateParametersAreErrorsNamingFeatureAndParameter) {
  const auto bad = StatusCode::kInvalidArgument;
  ExpectError(PipeFeature{{0, 0, 0}, {1, 0, 0}, 0, 0}, bad, "outer_diameter must be > 0");
  ExpectError(PipeFeature{{0, 0, 0}, {0, 0, 0}, 0.1, 0}, bad, "length");
  ExpectError(PipeFeature{{0, 0, 0}, {1, 0, 0}, 0.1, 0.05}, bad, "wall_thickness");
  ExpectError(PipeFeature{{0, 0, NAN}, {1, 0, 0}, 0.1, 0}, bad, "start is not a finite point");
  ExpectError(ElbowFeature{{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.5, 0, 0.2}, bad, "angle");
  ExpectError(ElbowFeature{{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.5, 3.2, 0.2}, bad, "(0, pi]");
  ExpectError(ElbowFeature{{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.1, 1, 0.2}, bad, "bend_radius");
  ExpectError(ElbowFeature{{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, 0.5, 1, 0.2}, bad, "start_dir");
  ExpectError(TeeFeature{{0, 0, 0}, {1, 0, 0}, {0.5, 0.1, 0}, {0.5, 1, 0}, 0.2, 0.2}, bad,
              "branch_origin must lie on the run's axis");
  ExpectError(ReducerFeature{{0, 0, 0}, {0, 0, 1}, 0.2, 0.1, {1, 0, 1}, 0.05}, bad, "offset_dir");
  ExpectError(CapFeature{{0, 0, 0}, {1, 0, 0}, 0.2, 0}, bad, "height");
  ExpectError(FlangeFeature{{0, 0, 0}, {1, 0, 0}, FlangeKind::kSlipOn, 0.2, 0.02, 0.3}, bad,
              "bore_diameter");
  ExpectError(FlangeFeature{{0, 0, 0}, {1, 0, 0}, FlangeKind::kWeldNeck, 0.4, 0.02, 0.2, 0.1, 0.1},
              bad, "hub_diameter");
  ExpectError(SteelFeature{{0, 0, 0}, {1, 0, 0}, {0, 0, 1}, SectionKind::kH, 0.2, 0.2, 0.01, 0.1},
              bad, "flange_thickness");
  ExpectError(SteelFeature{{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, SectionKind::kBar, 0.2, 0.2}, bad,
              "up and the axis must be perpendicular");
  ExpectError(BallFeature{{0, 0, 0}, -1}, bad, "radius");
  ExpectError(BoxFeature{{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {1, 1, 1}}, bad, "y_axis must be a unit");
  ExpectError(BoxFeature{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 1}}, bad, "size y");
}

TEST(ModelSolid, BadPolygonsAreErrors) {
  const auto bad = StatusCode::kInvalidArgument;
  auto prism = [](std::vector<std::array<double, 2>> polygon, Vec3 u = {1, 0, 0}) {
    return PrismFeature{{0, 0, 0}, {0, 0, 1}, u, std::move(polygon), 0.1};
  };
  ExpectError(prism({{0, 0}, {1, 0}, {0, 1}, {1, 1}}), bad, "self-intersecting");  // a bow tie
  ExpectError(prism({{0, 0}, {1, 0}}), bad, "2 vertices");
  ExpectError(prism({{0, 0}, {1, 0}, {1, 0}, {0, 1}}), bad, "repeats");
  ExpectError(prism({{0, 0}, {1, 0}, {2, 0}}), bad, "double back");  // collinear: no area
  ExpectError(prism({{0, 0}, {2, 0}, {1, 0}, {1, 1}}), bad, "double back");
  ExpectError(prism({{0, 0}, {1, 0}, {0, 1}}, {0.6, 0, 0.8}), bad,
              "the polygon does not lie in the plane");
}

TEST(ModelSolid, BadBooleansAreErrors) {
  auto model = TwoBoxes(BooleanOp::kUnion);
  // Without its operands.
  auto alone = MakeSolid(model[2]);
  ASSERT_FALSE(alone.ok());
  EXPECT_EQ(alone.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(alone.status().message().find("needs its operands"), std::string::npos);
  // A missing operand.
  model[2].geometry = BooleanFeature{BooleanOp::kUnion, {1, 9}};
  auto missing = MakeSolid(model[2], model);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("operand 9 is not in the model"), std::string::npos);
  // One operand only.
  model[2].geometry = BooleanFeature{BooleanOp::kUnion, {1}};
  EXPECT_FALSE(MakeSolid(model[2], model).ok());
  // A cycle.
  model[2].geometry = BooleanFeature{BooleanOp::kUnion, {1, 3}};
  auto cycle = MakeSolid(model[2], model);
  ASSERT_FALSE(cycle.ok());
  EXPECT_NE(cycle.status().message().find("cycle"), std::string::npos);
  // Disjoint operands: the intersection is empty.
  model[1].geometry = BoxFeature{{5, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 1}};
  model[2].geometry = BooleanFeature{BooleanOp::kIntersection, {1, 2}};
  auto empty = MakeSolid(model[2], model);
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().code(), StatusCode::kUnsupported);
  EXPECT_NE(empty.status().message().find("feature 3 'two boxes' (boolean)"), std::string::npos);
  EXPECT_NE(empty.status().message().find("empty"), std::string::npos);
  // An operand that cannot be made names both.
  model[1].geometry = BallFeature{{0, 0, 0}, 0};
  auto broken = MakeSolid(model[2], model);
  ASSERT_FALSE(broken.ok());
  EXPECT_NE(broken.status().message().find("feature 3"), std::string::npos);
  EXPECT_NE(broken.status().message().find("feature 2"), std::string::npos);
}

TEST(ModelSolid, TessellationIsClosedWithTheVolumeWithinTheChordalError) {
  const double s = std::sqrt(0.5);
  const std::vector<FeatureGeometry> parts = {
      PipeFeature{{0, 0, 0}, {0, 0, 2}, 0.2, 0},
      PipeFeature{{0, 0, 0}, {0, 2, 0}, 0.2, 0.02},
      ElbowFeature{{0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0.3, kPi / 2, 0.2},
      TeeFeature{{0, 0, 0}, {1, 0, 0}, {0.5, 0, 0}, {0.5, 0, 0.5}, 0.2, 0.1},
      ReducerFeature{{0, 0, 0}, {0.3, 0, 0}, 0.3, 0.2, {0, 0, 1}, 0.05},
      CapFeature{{0, 0, 0}, {0, 0, 1}, 0.3, 0.08},
      FlangeFeature{{0, 0, 0}, {0, 0, 1}, FlangeKind::kWeldNeck, 0.4, 0.03, 0.2, 0.25, 0.1},
      SteelFeature{{0, 0, 0}, {3, 0, 0}, {0, 0, 1}, SectionKind::kH, 0.3, 0.3, 0.01, 0.015},
      BallFeature{{0, 0, 0}, 0.5},
      BoxFeature{{0, 0, 0}, {s, s, 0}, {-s, s, 0}, {1, 2, 3}},
      PrismFeature{
          {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}}, 0.2}};
  const double tolerance = 0.001;
  for (const FeatureGeometry& part : parts) {
    SCOPED_TRACE(std::string(FeatureTypeName(part)));
    const Solid solid = Build(part);
    auto mesh = solid.Tessellate(tolerance);
    ASSERT_TRUE(mesh.ok()) << mesh.status().ToString();
    EXPECT_GT(mesh->triangles.size(), 4u);
    EXPECT_EQ(CountUnpairedEdges(*mesh), 0u);
    // Every mesh point lies within the tolerance of the surface: the volumes differ by at most
    // the area times it.
    EXPECT_NEAR(SignedVolume(*mesh), solid.Volume(), solid.SurfaceArea() * tolerance);
  }
  EXPECT_FALSE(Build(BallFeature{{0, 0, 0}, 1}).Tessellate(0).ok());
}

}  // namespace
}  // namespace asbuilt
