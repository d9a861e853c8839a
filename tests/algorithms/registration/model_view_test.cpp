// The model side of scan-to-model registration: triangles sampled evenly whatever their shape
// (model_sampling.hpp), and a scan judged along its rays where the model lies (model_view.hpp).
#include "algorithms/registration/model_view.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "algorithms/registration/model_sampling.hpp"

namespace asbuilt {
namespace {

using Triangles = std::vector<std::array<std::uint32_t, 3>>;

// The monument's first step: a 30 × 30 × 2 m box, 12 triangles, the risers long and thin.
void Box(std::vector<Vec3>& v, Triangles& t) {
  v = {{-15, -15, 0}, {15, -15, 0}, {15, 15, 0}, {-15, 15, 0},
       {-15, -15, 2}, {15, -15, 2}, {15, 15, 2}, {-15, 15, 2}};
  t = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
       {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
}

TEST(ModelSampling, EveryTriangleGetsPointsInProportionToItsArea) {
  std::vector<Vec3> v;
  Triangles t;
  Box(v, t);
  const double area = 2 * 900 + 4 * 60;
  const double spacing = 0.1;
  const ScanCloud cloud = SampleTriangles(v, t, spacing, 1'000'000);
  EXPECT_EQ(cloud.voxel, spacing);
  EXPECT_NEAR(double(cloud.points.size()), area / (spacing * spacing), 0.03 * area / 0.01);
  // Each side (two riser triangles, 60 m²) gets its share: 6000 points, not a few of the budget
  // the lattice along the longest edge used to spend on the first triangles.
  const std::array<Vec3, 4> outward{{{0, -1, 0}, {1, 0, 0}, {0, 1, 0}, {-1, 0, 0}}};
  for (const Vec3& n : outward) {
    std::size_t count = 0;
    for (const Vec3f& m : cloud.normals)
      count += std::abs(m[0] - n[0]) + std::abs(m[1] - n[1]) + std::abs(m[2] - n[2]) < 1e-5;
    EXPECT_NEAR(double(count), 60 / (spacing * spacing), 0.05 * 6000) << n[0] << "," << n[1];
  }
  for (const Vec3f& p : cloud.points) {
    EXPECT_LE(std::abs(p[0]), 15.0001);
    EXPECT_LE(std::abs(p[1]), 15.0001);
  }
  // Under a bound the spacing grows (by √2) and still every side is sampled.
  const ScanCloud coarse = SampleTriangles(v, t, spacing, 20'000);
  EXPECT_LE(coarse.points.size(), 20'000u);
  EXPECT_GT(coarse.voxel, spacing);
  std::size_t back = 0;  // the last side in the file
  for (const Vec3f& m : coarse.normals)
    back += m[0] < -0.99f;
  EXPECT_GT(back, 100u);
  EXPECT_EQ(CountTriangleSamples(v, t, coarse.voxel), coarse.points.size());
}

// A wall at y = 10 seen from the origin: the scan's samples on it agree, samples behind it were
// seen through it, samples in front are what the model lacks; directions without model count not.
TEST(ModelView, TheRaysSayWhereAScanLiesAgainstTheModel) {
  const std::vector<Vec3> v{{-5, 10, -2}, {5, 10, -2}, {5, 10, 3}, {-5, 10, 3}};
  const Triangles t{{0, 1, 2}, {0, 2, 3}};
  const ScanCloud model = SampleTriangles(v, t, 0.05, 1'000'000);
  auto wall_at = [](double y, double from_x, double to_x) {
    ScanCloud scan;
    for (double x = from_x; x <= to_x; x += 0.1)
      for (double z = -1.5; z <= 2.5; z += 0.1) {
        scan.points.push_back({float(x * y / 10), float(y), float(z * y / 10)});
        scan.normals.push_back({0, -1, 0});
      }
    return scan;
  };
  const RigidTransform identity;
  const ModelAgreement on = AgreementOf(model, wall_at(10, -4, 4), identity);
  EXPECT_GT(on.in_view, 3000u);
  EXPECT_EQ(on.agree, on.in_view);
  const ModelAgreement behind = AgreementOf(model, wall_at(11, -4, 4), identity);
  EXPECT_EQ(behind.behind, behind.in_view);
  EXPECT_GT(behind.BehindShare(), 0.99);
  const ModelAgreement front = AgreementOf(model, wall_at(9, -4, 4), identity);
  EXPECT_EQ(front.in_front, front.in_view);
  // Beyond the wall's edges (x beyond ±5 at y = 10): no model that way, not counted.
  const ModelAgreement beside = AgreementOf(model, wall_at(10, 6, 9), identity);
  EXPECT_EQ(beside.in_view, 0u);
  // The pose puts the scanner 1 m nearer the wall: what it saw 10 m away lies behind the model.
  RigidTransform nearer;
  nearer.translation = {0, 1, 0};
  EXPECT_GT(AgreementOf(model, wall_at(10, -3, 3), nearer).BehindShare(), 0.99);

}

}  // namespace
}  // namespace asbuilt
