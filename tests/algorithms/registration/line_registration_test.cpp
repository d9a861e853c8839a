// Kamgar-Parsi line registration (algorithms/registration/line_registration.hpp, seed 001
// eqs 4.3–4.10) and the shared quaternion solution (absolute_orientation.hpp) on synthetic line
// sets with known poses.
#include "algorithms/registration/line_registration.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "algorithms/registration/absolute_orientation.hpp"
#include "tests/algorithms/registration/synthetic_lines.hpp"

namespace asbuilt {
namespace {

using testing::LineScene;
using testing::Pose;

std::vector<LineMatch> Identity(std::size_t n) {
  std::vector<LineMatch> matches;
  for (std::uint32_t k = 0; k < n; ++k)
    matches.push_back({k, k});
  return matches;
}

TEST(AbsoluteOrientation, RecoversARotationOfHalfATurnAndATranslation) {
  const RigidTransform truth = Pose({1, -2, 0.5}, 179, {10, -3, 2});
  std::vector<Vec3> source = {{0, 0, 0}, {1, 0, 0}, {0, 2, 0}, {0, 0, 3}, {1, 1, 1}};
  std::vector<Vec3> target;
  for (const Vec3& p : source)
    target.push_back(Apply(truth, p));
  const auto got = AbsoluteOrientation(source, target);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_LT(RotationErrorDegrees(*got, truth), 1e-9);
  EXPECT_LT(TranslationError(*got, truth), 1e-9);
  EXPECT_FALSE(AbsoluteOrientation(std::span(source).first(2), std::span(target).first(2)).ok());
}

TEST(LineRegistration, RegistersARoomMovedByHalfATurnAndTenMetres) {
  const LineScene source = testing::Room();
  for (const RigidTransform& truth :
       {Pose({0, 0, 1}, 180, {10, 0, 0}), Pose({0.3, -0.2, 1}, 135, {-6, 7, 1.5}),
        Pose({1, 1, 0}, 60, {0.5, 0.2, -0.1})}) {
    const LineScene target = testing::Transformed(source, truth);
    const auto got = RegisterLines(source.lines, target.lines, Identity(source.lines.size()));
    ASSERT_TRUE(got.ok()) << got.status().ToString();
    EXPECT_EQ(got->method, "lines");
    EXPECT_TRUE(got->converged);
    EXPECT_LT(RotationErrorDegrees(got->target_from_source, truth), 1e-7);
    EXPECT_LT(TranslationError(got->target_from_source, truth), 1e-6);
    EXPECT_LT(got->residual_rms, 1e-6);
    EXPECT_EQ(got->residuals.size(), source.lines.size());
    EXPECT_TRUE(got->warnings.empty()) << got->warnings.front();
  }
}

TEST(LineRegistration, DecidesTheSignOfMatchesWhoseDirectionsAreOpposite) {
  const LineScene source = testing::PipeRack();
  const RigidTransform truth = Pose({0.1, 0.2, 1}, -100, {3, -8, 0.4});
  LineScene target = testing::Transformed(source, truth);
  for (std::size_t k = 0; k < target.lines.size(); k += 2) {  // every other one turned round
    PlaneLine& line = target.lines[k];
    std::swap(line.start, line.end);
    for (double& d : line.direction)
      d = -d;
  }
  const auto got = RegisterLines(source.lines, target.lines, Identity(source.lines.size()));
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_LT(RotationErrorDegrees(got->target_from_source, truth), 1e-7);
  EXPECT_LT(TranslationError(got->target_from_source, truth), 1e-6);
  EXPECT_TRUE(got->warnings.empty());
}

TEST(LineRegistration, TwoNonParallelLinesFixThePoseAndOneIsRefused) {
  const LineScene source = testing::Room();
  const RigidTransform truth = Pose({0, 1, 1}, 170, {2, 9, -1});
  const LineScene target = testing::Transformed(source, truth);
  // Lines 0 (along x) and 4 (along y) of the room.
  const std::vector<LineMatch> two = {{0, 0}, {4, 4}};
  const auto got = RegisterLines(source.lines, target.lines, two);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_LT(RotationErrorDegrees(got->target_from_source, truth), 1e-6);
  EXPECT_LT(TranslationError(got->target_from_source, truth), 1e-6);
  const auto one = RegisterLines(source.lines, target.lines, std::span(two).first(1));
  EXPECT_EQ(one.status().code(), StatusCode::kInvalidArgument);
  LineRegistrationOptions too_long;
  too_long.virtual_length = 1000;
  EXPECT_EQ(RegisterLines(source.lines, target.lines, two, too_long).status().code(),
            StatusCode::kInvalidArgument);
  const std::vector<LineMatch> bad = {{0, 0}, {4, 400}};
  const auto out_of_range = RegisterLines(source.lines, target.lines, bad);
  EXPECT_EQ(out_of_range.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(out_of_range.status().message().find("match 1 (source 4, target 400)"),
            std::string::npos)
      << out_of_range.status().message();
}

// Seed 001 Fig 4.4b: the same pose for l = 0.1, 10 and 100, converging in about 8–11 iterations
// from s_n = 0. The seed does not say when it stops; the s_n converge linearly, so a 1 mm
// tolerance takes about the seed's count and the 1e-9 m default, which the 1e-6 agreement
// needs, about three times as many.
TEST(LineRegistration, GivesTheSamePoseForVirtualLengthsOfATenthTenAndAHundred) {
  const LineScene source = testing::Room();
  const RigidTransform truth = Pose({0.2, 0.1, 1}, 150, {8, -4, 0.5});
  const LineScene target = testing::Transformed(source, truth);
  std::vector<PairRegistration> results;
  for (double l : {0.1, 10.0, 100.0}) {
    LineRegistrationOptions options;
    options.virtual_length = l;
    const auto got =
        RegisterLines(source.lines, target.lines, Identity(source.lines.size()), options);
    ASSERT_TRUE(got.ok()) << got.status().ToString();
    EXPECT_TRUE(got->converged);
    std::printf("l = %g: %d iterations, residual %.3g m\n", l, got->iterations, got->residual_rms);
    EXPECT_LE(got->iterations, 80) << "l = " << l;
    results.push_back(*got);
    options.tolerance = 1e-3;
    const auto coarse =
        RegisterLines(source.lines, target.lines, Identity(source.lines.size()), options);
    ASSERT_TRUE(coarse.ok());
    std::printf("  to 1 mm: %d iterations\n", coarse->iterations);
    EXPECT_LE(coarse->iterations, l < 1 ? 25 : 15) << "l = " << l;
    EXPECT_LT(TranslationError(coarse->target_from_source, truth), 0.002);
  }
  for (const PairRegistration& r : results) {
    for (int k = 0; k < 9; ++k)
      EXPECT_NEAR(r.target_from_source.rotation[k], results[0].target_from_source.rotation[k],
                  1e-6);
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(r.target_from_source.translation[k], results[0].target_from_source.translation[k],
                  1e-6);
    EXPECT_LT(RotationErrorDegrees(r.target_from_source, truth), 1e-6);
  }
}

TEST(LineRegistration, StaysWithinTheNoiseOfNoisyLines) {
  std::mt19937 rng(7);
  const LineScene source = testing::PipeRack();
  const RigidTransform truth = Pose({-0.3, 0.4, 1}, 75, {-9, 2, 0.8});
  LineScene target = testing::Transformed(source, truth);
  testing::AddNoise(target, 0.002, 0.005, 0.2, rng);  // 0.1°, 5 mm
  const auto got = RegisterLines(source.lines, target.lines, Identity(source.lines.size()));
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_LT(RotationErrorDegrees(got->target_from_source, truth), 0.05);
  EXPECT_LT(TranslationError(got->target_from_source, truth), 0.01);
  EXPECT_LT(got->residual_rms, 0.02);
  EXPECT_GT(got->residual_rms, 0.001);
  EXPECT_TRUE(got->warnings.empty());
}

TEST(LineRegistration, FlagsACorridorAndGivesNoInformationAlongIt) {
  const LineScene source = testing::Corridor();
  const RigidTransform truth = Pose({0, 0, 1}, 30, {1, 2, 0});
  const LineScene target = testing::Transformed(source, truth);
  const auto got = RegisterLines(source.lines, target.lines, Identity(source.lines.size()));
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  ASSERT_FALSE(got->warnings.empty());
  EXPECT_NE(got->warnings.back().find("parallel"), std::string::npos) << got->warnings.back();
  EXPECT_NE(got->warnings.back().find("not determined"), std::string::npos);
  // The rotation is fixed (the four edges are not in one plane) and the translation across the
  // corridor too; along it the information is zero.
  EXPECT_LT(RotationErrorDegrees(got->target_from_source, truth), 1e-6);
  const Vec3 along = Rotate(truth, {1, 0, 0});
  double info_along = 0, info_across = 0;
  const Vec3 across = Rotate(truth, {0, 1, 0});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      info_along += along[i] * got->information[6 * (3 + i) + 3 + j] * along[j];
      info_across += across[i] * got->information[6 * (3 + i) + 3 + j] * across[j];
    }
  EXPECT_LT(std::abs(info_along), 1e-6 * info_across);
  EXPECT_GT(info_across, 0);
}

TEST(LineRegistration, NamesAWrongMatchAndShowsItInTheResidual) {
  const LineScene source = testing::Room();
  const RigidTransform truth = Pose({0, 0, 1}, 90, {3, 1, 0});
  const LineScene target = testing::Transformed(source, truth);
  std::vector<LineMatch> matches = Identity(source.lines.size());
  std::swap(matches[2].target, matches[17].target);  // two lines of different places swapped
  const auto got = RegisterLines(source.lines, target.lines, matches);
  ASSERT_TRUE(got.ok()) << got.status().ToString();
  EXPECT_GT(got->residual_rms, 0.1);
  ASSERT_FALSE(got->warnings.empty());
  bool named = false;
  for (const std::string& w : got->warnings)
    named |= w.find("match 2 (source 2, target 17)") != std::string::npos ||
             w.find("match 17 (source 17, target 2)") != std::string::npos;
  EXPECT_TRUE(named);
}

}  // namespace
}  // namespace asbuilt
