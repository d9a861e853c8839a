#include "storage/rigid_transform.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace asbuilt {
namespace {

RigidTransform Turn(const Vec3& axis, double degrees, const Vec3& translation) {
  auto transform = FromAxisAngle(axis, degrees, translation);
  EXPECT_TRUE(transform.ok());
  return *transform;
}

void ExpectNear(const Vec3& a, const Vec3& b, double tolerance) {
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(a[i], b[i], tolerance) << "component " << i;
}

TEST(RigidTransform, ComposeAppliesTheRightOneFirst) {
  const RigidTransform a = Turn({0, 0, 1}, 90, {1, 0, 0});
  const RigidTransform b = Turn({1, 0, 0}, 90, {0, 2, 0});
  const Vec3 p{0.3, -1.2, 2.5};
  ExpectNear(Apply(Compose(a, b), p), Apply(a, Apply(b, p)), 1e-12);
  // A quarter turn about z takes x to y.
  ExpectNear(Rotate(a, {1, 0, 0}), {0, 1, 0}, 1e-12);
}

TEST(RigidTransform, InverseUndoesTheTransform) {
  const RigidTransform t = Turn({1, 2, 3}, 37, {4, -5, 6});
  const Vec3 p{1, 2, 3};
  ExpectNear(Apply(Inverse(t), Apply(t, p)), p, 1e-12);
  EXPECT_NEAR(RotationErrorDegrees(Compose(t, Inverse(t)), RigidTransform{}), 0, 1e-9);
}

TEST(RigidTransform, PoseAndQuaternionRoundTrip) {
  const RigidTransform t = Turn({-1, 0.5, 2}, 123, {10, 20, -30});
  auto back = FromPose(ToPose(t));
  ASSERT_TRUE(back.ok());
  EXPECT_LT(RotationErrorDegrees(t, *back), 1e-9);
  EXPECT_LT(TranslationError(t, *back), 1e-12);
  auto q = ToQuaternion(t);
  EXPECT_GE(q[0], 0);
  auto fromq = FromQuaternion(q, t.translation);
  ASSERT_TRUE(fromq.ok());
  EXPECT_LT(RotationErrorDegrees(t, *fromq), 1e-9);
}

TEST(RigidTransform, FromPoseRefusesWhatIsNotARigidMotion) {
  std::array<double, 16> scaled = ToPose(RigidTransform{});
  scaled[0] = 2;
  EXPECT_EQ(FromPose(scaled).status().code(), StatusCode::kInvalidArgument);
  std::array<double, 16> mirrored = ToPose(RigidTransform{});
  mirrored[10] = -1;
  EXPECT_EQ(FromPose(mirrored).status().code(), StatusCode::kInvalidArgument);
  std::array<double, 16> projective = ToPose(RigidTransform{});
  projective[12] = 0.1;
  EXPECT_EQ(FromPose(projective).status().code(), StatusCode::kInvalidArgument);
  EXPECT_FALSE(FromQuaternion({0, 0, 0, 0}, {0, 0, 0}).ok());
  EXPECT_FALSE(FromAxisAngle({0, 0, 0}, 10, {0, 0, 0}).ok());
}

TEST(RigidTransform, RotationErrorIsTheAngleBetweenEstimates) {
  const RigidTransform a = Turn({0, 1, 0}, 10, {0, 0, 0});
  const RigidTransform b = Compose(a, Turn({1, 1, 0}, 0.015, {0, 0, 0.002}));
  EXPECT_NEAR(RotationErrorDegrees(a, b), 0.015, 1e-9);
  EXPECT_NEAR(RotationErrorDegrees(RigidTransform{}, Turn({0, 0, 1}, 180, {0, 0, 0})), 180, 1e-9);
}

}  // namespace
}  // namespace asbuilt
