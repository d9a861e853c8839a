// Editing features: move and rotate every type (points move, directions turn, sizes stay — checked
// against a list of each type's fields kept here, so a field the edit forgets shows), copies
// with new ids at a step, and what move, copy and delete take along in a model.
#include "algorithms/model/feature_edit.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "storage/model_validation.hpp"
#include "tests/support/feature_samples.hpp"

namespace asbuilt {
namespace {

using testing::SampleFeatures;

// Each type's fields by role: points, directions and everything else (sizes, angles, kinds).
struct Fields {
  std::vector<Vec3> points, directions;
  std::vector<double> sizes;
};

struct Classify {
  Fields& f;
  void operator()(const PipeFeature& g) {
    f.points = {g.start, g.end};
    f.sizes = {g.outer_diameter, g.wall_thickness};
  }
  void operator()(const ElbowFeature& g) {
    f.points = {g.centre};
    f.directions = {g.normal, g.start_dir};
    f.sizes = {g.bend_radius, g.angle, g.outer_diameter};
  }
  void operator()(const TeeFeature& g) {
    f.points = {g.run_start, g.run_end, g.branch_origin, g.branch_end};
    f.sizes = {g.run_diameter, g.branch_diameter};
  }
  void operator()(const ReducerFeature& g) {
    f.points = {g.start, g.end};
    f.directions = {g.offset_dir};
    f.sizes = {g.start_diameter, g.end_diameter, g.eccentric_offset};
  }
  void operator()(const CapFeature& g) {
    f.points = {g.base};
    f.directions = {g.direction};
    f.sizes = {g.outer_diameter, g.height};
  }
  void operator()(const FlangeFeature& g) {
    f.points = {g.face};
    f.directions = {g.direction};
    f.sizes = {double(g.kind),  g.outer_diameter, g.thickness,
               g.bore_diameter, g.hub_diameter,   g.hub_length};
  }
  void operator()(const SteelFeature& g) {
    f.points = {g.start, g.end};
    f.directions = {g.up};
    f.sizes = {double(g.kind), g.depth, g.width, g.web_thickness, g.flange_thickness};
  }
  void operator()(const BallFeature& g) {
    f.points = {g.centre};
    f.sizes = {g.radius};
  }
  void operator()(const PrismFeature& g) {
    f.points = {g.origin};
    f.directions = {g.normal, g.u_axis};
    for (const auto& p : g.polygon)
      f.sizes.insert(f.sizes.end(), {p[0], p[1]});
    f.sizes.push_back(g.thickness);
  }
  void operator()(const BoxFeature& g) {
    f.points = {g.centre};
    f.directions = {g.x_axis, g.y_axis};
    f.sizes = {g.size[0], g.size[1], g.size[2]};
  }
  void operator()(const BooleanFeature& g) {
    f.sizes = {double(g.op)};
    for (const std::uint64_t operand : g.operands)
      f.sizes.push_back(double(operand));
  }
};

Fields Of(const Feature& feature) {
  Fields f;
  std::visit(Classify{f}, feature.geometry);
  return f;
}

void ExpectNear(const Vec3& got, const Vec3& want, const std::string& what) {
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(got[i], want[i], 1e-12) << what << " [" << i << "]";
}

// `moved` is `f` under p ↦ R p + t with R the rotation `turn` (a direction map).
void ExpectMoved(const Feature& f, const Feature& moved, const RigidTransform& motion) {
  const Fields before = Of(f), after = Of(moved);
  const std::string type(FeatureTypeName(f.geometry));
  ASSERT_EQ(before.points.size(), after.points.size());
  for (std::size_t i = 0; i < before.points.size(); ++i)
    ExpectNear(after.points[i], Apply(motion, before.points[i]), type + " point");
  for (std::size_t i = 0; i < before.directions.size(); ++i)
    ExpectNear(after.directions[i], Rotate(motion, before.directions[i]), type + " direction");
  EXPECT_EQ(after.sizes, before.sizes) << type << ": sizes stay";
  EXPECT_EQ(moved.id, f.id);
  EXPECT_EQ(moved.sources, f.sources);
  EXPECT_EQ(moved.connections, f.connections);
  EXPECT_EQ(moved.standard, f.standard);
  EXPECT_TRUE(ValidateFeature(moved).ok()) << ValidateFeature(moved).ToString();
}

TEST(FeatureEdit, TranslatesPointsOfEveryTypeAndKeepsDirectionsAndSizes) {
  const RigidTransform by = Translation({1.5, -2, 0.25});
  for (const Feature& f : SampleFeatures()) {
    const Feature moved = Moved(f, by);
    ExpectMoved(f, moved, by);
    const Fields before = Of(f), after = Of(moved);
    EXPECT_EQ(after.directions, before.directions) << "exactly: a translation turns nothing";
    for (std::size_t i = 0; i < before.points.size(); ++i)
      EXPECT_EQ(after.points[i][0], before.points[i][0] + 1.5);
  }
}

TEST(FeatureEdit, RotatesEveryTypeAboutAnAxisThroughAPoint) {
  const auto turn = Rotation({1, 1, 0.5}, {2, -1, 3}, 0.7);
  ASSERT_TRUE(turn.ok());
  for (const Feature& f : SampleFeatures())
    ExpectMoved(f, Moved(f, *turn), *turn);
}

TEST(FeatureEdit, RotationTurnsRightHandedAboutTheGivenPoint) {
  const auto quarter = Rotation({0, 0, 2}, {1, 1, 0}, std::numbers::pi / 2);
  ASSERT_TRUE(quarter.ok());
  ExpectNear(Apply(*quarter, {2, 1, 5}), {1, 2, 5}, "x → y about (1, 1)");
  ExpectNear(Apply(*quarter, {1, 1, -3}), {1, 1, -3}, "a point on the axis stays");
  // The elbow's start port (centre + r·start_dir) turns with it.
  const Feature elbow = SampleFeatures()[1];
  const auto g = std::get<ElbowFeature>(Moved(elbow, *quarter).geometry);
  const Vec3 port{g.centre[0] + g.bend_radius * g.start_dir[0],
                  g.centre[1] + g.bend_radius * g.start_dir[1],
                  g.centre[2] + g.bend_radius * g.start_dir[2]};
  ExpectNear(port, Apply(*quarter, {4, 0, 1}), "elbow start port");
  EXPECT_FALSE(Rotation({0, 0, 0}, {0, 0, 0}, 1).ok());
  EXPECT_FALSE(Rotation({0, 0, 1}, {0, 0, 0}, std::nan("")).ok());
}

// Seed 000 Fig 12: an arch of a hall copied along the hall for the occluded ones.
TEST(FeatureEdit, CopiesNTimesAtAStepWithNewIds) {
  std::vector<Feature> arch = {SampleFeatures()[0], SampleFeatures()[1]};  // connected pair
  const auto copies = CopyFeatures(arch, 40, 3, {0, 6, 0});
  ASSERT_TRUE(copies.ok()) << copies.status().ToString();
  ASSERT_EQ(copies->size(), 6u);
  for (int k = 1; k <= 3; ++k) {
    const Feature& pipe = (*copies)[2 * (k - 1)];
    const Feature& elbow = (*copies)[2 * (k - 1) + 1];
    EXPECT_EQ(pipe.id, 40u + 2 * (k - 1));
    EXPECT_EQ(elbow.id, pipe.id + 1);
    const Fields original = Of(arch[0]), copied = Of(pipe);
    for (std::size_t i = 0; i < original.points.size(); ++i)
      ExpectNear(copied.points[i], Apply(Translation({0, 6.0 * k, 0}), original.points[i]), "copy");
    EXPECT_EQ(copied.sizes, original.sizes);
    EXPECT_EQ(pipe.name, "line 3 pipe 1 copy " + std::to_string(k));
    EXPECT_TRUE(pipe.sources.empty()) << "no scan point explains a copy";
    EXPECT_EQ(pipe.connections, (std::vector<Connection>{{1, elbow.id, 0}}));
    EXPECT_EQ(elbow.connections, (std::vector<Connection>{{0, pipe.id, 1}}));
  }
  EXPECT_TRUE(ValidateModel(*copies).ok()) << ValidateModel(*copies).ToString();
  // A copy of the pipe alone drops its connection to the elbow not copied.
  const auto lone = CopyFeatures({arch[0]}, 50, 1, {1, 0, 0});
  ASSERT_TRUE(lone.ok());
  EXPECT_TRUE(lone->front().connections.empty());
  EXPECT_FALSE(CopyFeatures(arch, 50, 0, {0, 0, 0}).ok());
  EXPECT_FALSE(CopyFeatures({SampleFeatures()[10]}, 50, 1, {0, 0, 0}).ok())
      << "a boolean without its operands";
}

FeatureModel SampleModel() {
  return {1, SampleFeatures()};
}

TEST(FeatureEdit, MoveAndCopyTakeABooleansOperandsAlong) {
  const FeatureModel model = SampleModel();
  const auto move = MoveEdit(model, {11}, Translation({0, 0, 1}));
  ASSERT_TRUE(move.ok());
  EXPECT_EQ(move->description, "move boolean 11");
  std::vector<std::uint64_t> moved;
  for (const Feature& f : move->replaced)
    moved.push_back(f.id);
  EXPECT_EQ(moved, (std::vector<std::uint64_t>{8, 10, 11}));
  const auto copy = CopyEdit(model, {11}, 12, 2, {5, 0, 0});
  ASSERT_TRUE(copy.ok());
  EXPECT_EQ(copy->description, "copy boolean 11 2 times");
  ASSERT_EQ(copy->added.size(), 6u);
  // Copy 1: 8 → 12, 10 → 13, 11 → 14.
  EXPECT_EQ(std::get<BooleanFeature>(copy->added[2].geometry).operands,
            (std::vector<std::uint64_t>{13, 12}));
  EXPECT_EQ(copy->added[0].consumed_by, 14u);
  std::vector<Feature> after = model.features;
  after.insert(after.end(), copy->added.begin(), copy->added.end());
  EXPECT_TRUE(ValidateModel(after).ok()) << ValidateModel(after).ToString();
  EXPECT_EQ(MoveEdit(model, {99}, Translation({0, 0, 1})).status().code(), StatusCode::kNotFound);
}

TEST(FeatureEdit, DeleteDropsPartnersConnectionsAndRefusesALoneOperand) {
  const FeatureModel model = SampleModel();
  const auto pipe = DeleteEdit(model, {1});
  ASSERT_TRUE(pipe.ok());
  EXPECT_EQ(pipe->removed, std::vector<std::uint64_t>{1});
  ASSERT_EQ(pipe->replaced.size(), 1u);
  EXPECT_EQ(pipe->replaced[0].id, 2u);
  EXPECT_TRUE(pipe->replaced[0].connections.empty());
  const auto boolean = DeleteEdit(model, {11});
  ASSERT_TRUE(boolean.ok());
  EXPECT_EQ(boolean->removed, (std::vector<std::uint64_t>{8, 10, 11}));
  const auto operand = DeleteEdit(model, {8});
  ASSERT_FALSE(operand.ok());
  EXPECT_NE(operand.status().message().find("is an operand of boolean 11"), std::string::npos);
}

TEST(FeatureEdit, AssignIdsKeepsGivenIdsAndSkipsThemForTheRest) {
  std::vector<Feature> features(4);
  features[1].id = 8;
  features[3].id = 7;
  AssignIds(features, 7);
  EXPECT_EQ(features[0].id, 9u);
  EXPECT_EQ(features[1].id, 8u);
  EXPECT_EQ(features[2].id, 10u);
  EXPECT_EQ(features[3].id, 7u);
}

}  // namespace
}  // namespace asbuilt
