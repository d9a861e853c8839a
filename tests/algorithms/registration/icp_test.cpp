#include "algorithms/registration/icp.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "algorithms/registration/scan_cloud.hpp"
#include "tests/support/station_pair.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

// Two hall stations (720 × 360), simulated once for the whole binary. Static objects, not
// leaked pointers: at exit the pair's store closes first, then its directory (26 MB) is removed.
const testing::StationPair& HallPair() {
  static const testing::TempDir dir;
  static const testing::StationPair pair = [] {
    auto made = testing::MakeStationPair(dir.path().string(), {});
    EXPECT_TRUE(made.ok()) << made.status().ToString();
    return made.ok() ? std::move(made).value() : testing::StationPair{};
  }();
  return pair;
}

RigidTransform Perturbed(const RigidTransform& truth, double degrees, const Vec3& shift) {
  const RigidTransform turn = FromAxisAngle({0.3, -0.5, 1.0}, degrees, shift).value();
  return Compose(turn, truth);
}

bool HasWarning(const PairRegistration& r, const std::string& start) {
  for (const std::string& w : r.warnings)
    if (w.rfind(start, 0) == 0) return true;
  return false;
}

std::string Warnings(const PairRegistration& r) {
  std::string all;
  for (const std::string& w : r.warnings)
    all += w + "\n";
  return all;
}

TEST(ScanCloud, VoxelSampleStaysWithinItsBound) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-5, 5);
  std::vector<Vec3f> points(200'000);
  for (Vec3f& p : points)
    p = {u(rng), u(rng), 0.01f * u(rng)};
  CloudSampling sampling;
  sampling.voxel = 0.01;
  sampling.max_points = 5'000;
  const ScanCloud cloud = SamplePoints(points, {}, sampling);
  EXPECT_LE(cloud.points.size(), 5'000u);
  EXPECT_GT(cloud.points.size(), 5'000u / 8);
  EXPECT_GT(cloud.voxel, 0.01);
  ASSERT_EQ(cloud.normals.size(), cloud.points.size());
  for (const Vec3f& n : cloud.normals)
    EXPECT_GT(std::abs(n[2]), 0.95f);  // a slab in z: normals along z
}

TEST(Icp, RecoversAPerturbedHallStationPair) {
  const testing::StationPair& pair = HallPair();
  ScanIcpOptions options;
  options.icp.max_distance_start = 2.0;
  const RigidTransform initial = Perturbed(pair.truth, 5.0, {0.2, -0.2, 0.1});  // 0.3 m
  auto result = RegisterScansIcp(*pair.store, pair.source, pair.target, initial, options);
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_TRUE(result->converged) << Warnings(*result);
  EXPECT_TRUE(result->warnings.empty()) << Warnings(*result);
  EXPECT_EQ(result->method, "icp");
  EXPECT_LT(RotationErrorDegrees(result->target_from_source, pair.truth), 0.02);
  EXPECT_LT(TranslationError(result->target_from_source, pair.truth), 0.002);
  EXPECT_GT(result->overlap, 0.3);
  EXPECT_GT(result->correspondences, 1000u);
  EXPECT_LT(result->residual_rms, 0.01);
  EXPECT_GT(result->information[0], 0);
  EXPECT_GT(result->information[35], 0);
}

TEST(Icp, SamplesWithinTheMemoryBudgetAndRefusesOneTooSmall) {
  const testing::StationPair& pair = HallPair();
  ScanIcpOptions options;
  options.source_samples = 20'000;
  options.memory_bytes = 20'000 * kIcpSourceSampleBytes + 40'000 * kIcpTargetPointBytes;
  const auto samples = SampleScansForIcp(*pair.store, pair.source, pair.target, options);
  ASSERT_TRUE(samples.ok()) << samples.status().ToString();
  EXPECT_LE(samples->source.points.size(), 20'000u);
  EXPECT_GT(samples->source.points.size(), 10'000u);
  EXPECT_LE(samples->target.points.size(), 40'000u);
  EXPECT_GT(samples->target.points.size(), 20'000u);
  EXPECT_TRUE(samples->source.normals_from_layer);
  EXPECT_EQ(samples->target.points_read, pair.target.stats.points -
                                             samples->target.flagged_skipped -
                                             samples->target.no_normal_skipped);
  options.memory_bytes = 20'000 * kIcpSourceSampleBytes + 5'000 * kIcpTargetPointBytes;
  const auto refused = SampleScansForIcp(*pair.store, pair.source, pair.target, options);
  EXPECT_EQ(refused.status().code(), StatusCode::kInvalidArgument);
  EXPECT_NE(refused.status().message().find("target points"), std::string::npos)
      << refused.status().ToString();
}

// 1 % of each cloud's samples moved to random places with random normals.
void AddOutliers(ScanCloud& cloud, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1, 1);
  std::uniform_int_distribution<std::size_t> pick(0, cloud.points.size() - 1);
  for (std::size_t k = 0; k < cloud.points.size() / 100; ++k) {
    const std::size_t i = pick(rng);
    for (int d = 0; d < 3; ++d)
      cloud.points[i][d] += 0.5f * u(rng);
    Vec3f n{u(rng), u(rng), u(rng)};
    const float length = std::hypot(n[0], n[1], n[2]);
    cloud.normals[i] = {n[0] / length, n[1] / length, n[2] / length};
  }
}

TEST(Icp, IgnoresOnePercentOutliers) {
  const testing::StationPair& pair = HallPair();
  CloudSampling sampling;
  sampling.max_points = 100'000;
  ScanCloud source = SampleScan(*pair.store, pair.source, sampling).value();
  sampling.max_points = 1'000'000;
  ScanCloud target = SampleScan(*pair.store, pair.target, sampling).value();
  AddOutliers(source, 1);
  AddOutliers(target, 2);
  IcpOptions options;
  options.max_distance_start = 2.0;
  const PairRegistration result =
      RegisterPointToPlane(source, target, Perturbed(pair.truth, 4.0, {-0.25, 0.1, -0.1}), options);
  EXPECT_TRUE(result.converged) << Warnings(result);
  EXPECT_LT(RotationErrorDegrees(result.target_from_source, pair.truth), 0.02);
  EXPECT_LT(TranslationError(result.target_from_source, pair.truth), 0.002);
}

TEST(Icp, FlagsANonOverlappingPair) {
  const testing::StationPair& pair = HallPair();
  const RigidTransform far = Perturbed(pair.truth, 0, {200, 0, 0});
  auto result = RegisterScansIcp(*pair.store, pair.source, pair.target, far, {});
  ASSERT_TRUE(result.ok()) << result.status().ToString();
  EXPECT_FALSE(result->converged);
  EXPECT_LT(result->overlap, 0.01);
  EXPECT_TRUE(HasWarning(*result, "no overlap")) << Warnings(*result);
  EXPECT_LT(TranslationError(result->target_from_source, far), 1e-12);  // left as it was
}

// Points on a corridor's floor, ceiling and side walls (along x, no end walls) within 12 m of a
// scanner at (x0, 0, 1.5), in the scanner's frame, with 1 mm of noise.
std::vector<Vec3f> Corridor(double x0, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> along(-12, 12), across(-1.5, 1.5), up(0, 3);
  std::normal_distribution<double> noise(0, 0.001);
  std::vector<Vec3f> points;
  for (int k = 0; k < 120'000; ++k) {
    double x = x0 + along(rng), y, z;
    switch (k % 4) {
      case 0:
        y = across(rng), z = 0;
        break;
      case 1:
        y = across(rng), z = 3;
        break;
      case 2:
        y = -1.5, z = up(rng);
        break;
      default:
        y = 1.5, z = up(rng);
        break;
    }
    z += noise(rng), y += noise(rng);
    points.push_back(
        {static_cast<float>(x - x0), static_cast<float>(y), static_cast<float>(z - 1.5)});
  }
  return points;
}

TEST(Icp, FlagsACorridorAsDegenerate) {
  CloudSampling sampling;
  sampling.voxel = 0.05;
  const ScanCloud target = SamplePoints(Corridor(0, 1), {}, sampling);
  const ScanCloud source = SamplePoints(Corridor(3, 2), {}, sampling);
  const RigidTransform truth = FromAxisAngle({0, 0, 1}, 0, {3, 0, 0}).value();
  const PairRegistration result =
      RegisterPointToPlane(source, target, Perturbed(truth, 2.0, {0.1, 0.1, 0.05}), {});
  EXPECT_TRUE(HasWarning(result, "degenerate")) << Warnings(result);
  EXPECT_NE(Warnings(result).find("a translation along (1.00, 0.00, 0.00)"), std::string::npos)
      << Warnings(result);
  // What the geometry does constrain is recovered: the turn, and y and z.
  EXPECT_LT(RotationErrorDegrees(result.target_from_source, truth), 0.05);
  EXPECT_LT(std::abs(result.target_from_source.translation[1]), 0.005);
  EXPECT_LT(std::abs(result.target_from_source.translation[2]), 0.005);
}

// Points of a yard seen from (0, 0, 1.5), in that frame, with 1 mm of noise: ground within 15 m
// (90 % of the points), a wall across y = 5 and a short one across x = 8 (the monument's case:
// one surface that fits from the start outnumbers the ones that fix the rest).
std::vector<Vec3f> Yard(std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1), h(0, 3);
  std::normal_distribution<double> noise(0, 0.001);
  std::vector<Vec3f> points;
  for (int k = 0; k < 100'000; ++k) {
    double x, y, z;
    if (k % 10 < 9) {
      x = 15 * u(rng), y = 15 * u(rng), z = noise(rng);
    } else if (k % 30 != 29) {
      x = 10 * u(rng), y = 5 + noise(rng), z = h(rng);
    } else {
      x = 8 + noise(rng), y = 2.5 * u(rng), z = h(rng);
    }
    points.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(z - 1.5)});
  }
  return points;
}

// Under the residuals' MAD scale the ground's 1 mm noise would make both walls outliers (Tukey's
// cut-off 5 mm) while they are 0.1 m off: only the ground would steer, and the turn about z and
// the shifts in x and y would stay where the start put them. Each stage but the last floors the
// scale at its correspondence distance, so the walls steer until they fit.
TEST(Icp, AGroundThatFitsDoesNotHoldTheOtherSurfacesBack) {
  CloudSampling sampling;
  sampling.voxel = 0.05;
  const ScanCloud target = SamplePoints(Yard(1), {}, sampling);
  const ScanCloud source = SamplePoints(Yard(2), {}, sampling);
  const RigidTransform truth = FromAxisAngle({0, 0, 1}, 0, {0, 0, 0}).value();
  const RigidTransform start = FromAxisAngle({0, 0, 1}, 2.0, {0.05, 0.1, 0}).value();
  const PairRegistration result = RegisterPointToPlane(source, target, start, {});
  EXPECT_TRUE(result.converged) << Warnings(result);
  EXPECT_TRUE(result.warnings.empty()) << Warnings(result);
  EXPECT_LT(RotationErrorDegrees(result.target_from_source, truth), 0.02);
  EXPECT_LT(TranslationError(result.target_from_source, truth), 0.002);

  IcpOptions mad_only;
  mad_only.scale_floor_per_distance = 0;
  const PairRegistration held = RegisterPointToPlane(source, target, start, mad_only);
  EXPECT_GT(TranslationError(held.target_from_source, truth), 0.02) << Warnings(held);
}

}  // namespace
// The link the pose graph gets from a corridor says nothing along it: ICP left x at the start,
// so the information along the free direction it names is zero, and the rest is kept.
TEST(Icp, ADegenerateDirectionIsNamedAndLeftOutOfTheInformation) {
  CloudSampling sampling;
  sampling.voxel = 0.05;
  const ScanCloud target = SamplePoints(Corridor(0, 1), {}, sampling);
  const ScanCloud source = SamplePoints(Corridor(3, 2), {}, sampling);
  const RigidTransform truth = FromAxisAngle({0, 0, 1}, 0, {3, 0, 0}).value();
  const PairRegistration result =
      RegisterPointToPlane(source, target, Perturbed(truth, 2.0, {0.1, 0.1, 0.05}), {});
  ASSERT_EQ(result.free_directions.size(), 1u) << Warnings(result);
  const auto& d = result.free_directions[0];
  EXPECT_GT(std::abs(d[3]), 0.99);  // a translation along x
  const Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> info(
      result.information.data());
  const Eigen::Map<const Eigen::Matrix<double, 6, 1>> v(d.data());
  EXPECT_LT(v.dot(info * v), 1e-9 * info.trace());
  // y and z keep their information (the walls and the floor).
  EXPECT_GT(info(4, 4), 1e-3 * info.trace());
  EXPECT_GT(info(5, 5), 1e-3 * info.trace());
  // A pair that constrains everything leaves nothing free.
  const ScanCloud yard_target = SamplePoints(Yard(1), {}, sampling);
  const ScanCloud yard_source = SamplePoints(Yard(2), {}, sampling);
  EXPECT_TRUE(
      RegisterPointToPlane(yard_source, yard_target, RigidTransform{}, {}).free_directions.empty());
}

}  // namespace asbuilt
