#include "algorithms/update/distance_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "tests/algorithms/update/analytic_meshes.hpp"

namespace asbuilt {
namespace {

using testing::BoxMesh;
using testing::CylinderMesh;

constexpr double kTolerance = 1e-5;  // 0.01 mm

std::unique_ptr<DistanceModel> Build(const TriangleMesh& mesh) {
  auto model = DistanceModel::Build(mesh);
  EXPECT_TRUE(model.ok()) << model.status().ToString();
  return std::move(model).value();
}

TEST(DistanceField, PlaneOffsetsAreExactAndSigned) {
  // The top face z = 0 of a wide slab: points over its middle at known offsets above and below.
  const auto model = Build(BoxMesh({-10, -10, -2}, {10, 10, 0}));
  ASSERT_TRUE(model->is_signed());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> xy(-5, 5), offset(-0.5, 0.5);
  for (int i = 0; i < 2000; ++i) {
    const double h = offset(rng);
    EXPECT_NEAR(model->Distance({xy(rng), xy(rng), h}), h, kTolerance);
  }
}

TEST(DistanceField, CylinderOffsetsMatchTheRadius) {
  // 4096 segments: the polygon lies within r(1 − cos(π/n)) ≈ 0.15 µm of the cylinder.
  constexpr double r = 0.5;
  const auto model = Build(CylinderMesh(r, 4, 4096));
  ASSERT_TRUE(model->is_signed());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> angle(0, 2 * std::numbers::pi), z(1, 3), offset(-0.3, 0.3);
  std::vector<std::array<double, 3>> points;
  std::vector<double> truth;
  for (int i = 0; i < 5000; ++i) {
    const double a = angle(rng), h = offset(rng);
    points.push_back({(r + h) * std::cos(a), (r + h) * std::sin(a), z(rng)});
    truth.push_back(h);
  }
  std::vector<double> d(points.size());
  model->Distances(points, d);
  for (std::size_t i = 0; i < d.size(); ++i)
    ASSERT_NEAR(d[i], truth[i], kTolerance) << i;
}

TEST(DistanceField, BoxSignsInsideAndOutsideNearEdgesAndCorners) {
  const auto model = Build(BoxMesh({0, 0, 0}, {1, 1, 1}));
  // Inside: the distance to the nearest face, negative.
  EXPECT_NEAR(model->Distance({0.5, 0.5, 0.5}), -0.5, 1e-12);
  EXPECT_NEAR(model->Distance({0.1, 0.5, 0.7}), -0.1, 1e-12);
  EXPECT_NEAR(model->Distance({0.01, 0.02, 0.03}), -0.01, 1e-12);    // near a corner
  EXPECT_NEAR(model->Distance({0.5, 0.001, 0.999}), -0.001, 1e-12);  // near an edge
  // Outside beyond a face, an edge and a corner: where the face normal alone can mislead.
  EXPECT_NEAR(model->Distance({0.5, 0.5, 1.25}), 0.25, 1e-12);
  EXPECT_NEAR(model->Distance({1.3, 0.5, 1.4}), 0.5, 1e-12);
  EXPECT_NEAR(model->Distance({-0.1, -0.2, -0.2}), 0.3, 1e-12);
  EXPECT_NEAR(model->Distance({1.0 + 1e-3, 0.5, 1.0 + 1e-3}), std::sqrt(2e-6), 1e-12);
  // On the diagonals through corners and edges, where triangles of three faces tie.
  for (int i = 1; i <= 9; ++i) {
    const double t = i * 0.1;
    EXPECT_GT(model->Distance({1 + t, 1 + t, 1 + t}), 0) << t;
    EXPECT_GT(model->Distance({-t, 0.5, -t}), 0) << t;
    if (t < 0.5) {
      EXPECT_LT(model->Distance({t, t, t}), 0) << t;
    }
  }
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  for (int i = 0; i < 5000; ++i) {
    const std::array<double, 3> p{u(rng), u(rng), u(rng)};
    const bool inside = p[0] > 0 && p[0] < 1 && p[1] > 0 && p[1] < 1 && p[2] > 0 && p[2] < 1;
    const double d = model->Distance(p);
    EXPECT_EQ(d < 0, inside) << p[0] << " " << p[1] << " " << p[2] << " d " << d;
  }
}

TEST(DistanceField, OpenModelGivesUnsignedDistances) {
  TriangleMesh open = BoxMesh({0, 0, 0}, {1, 1, 1});
  open.triangles.resize(10);
  const auto model = Build(open);
  EXPECT_FALSE(model->is_signed());
  EXPECT_GT(model->unpaired_edges(), 0u);
  EXPECT_NEAR(model->Distance({0.5, 0.5, 0.25}), 0.25, 1e-12);
}

TEST(DistanceField, BadModelsAreRefused) {
  EXPECT_EQ(DistanceModel::Build(TriangleMesh{}).status().code(), StatusCode::kInvalidArgument);
  TriangleMesh bad = BoxMesh({0, 0, 0}, {1, 1, 1});
  bad.triangles[3][1] = 99;
  const auto refused = DistanceModel::Build(bad);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("triangle 3"), std::string::npos);
}

TEST(DistanceField, ChunksGiveTheSameAsOneGo) {
  // A sector: a fine grid 2 cm over the slab's top face, with a bump.
  const auto model = Build(BoxMesh({-10, -10, -2}, {10, 10, 0}));
  TriangleMesh sector;
  const std::uint32_t n = 300;
  for (std::uint32_t j = 0; j < n; ++j)
    for (std::uint32_t i = 0; i < n; ++i) {
      const double x = -3 + 6.0 * i / n, y = -3 + 6.0 * j / n;
      sector.vertices.push_back({x, y, 0.02 + 0.01 * std::sin(x) * std::cos(y)});
    }
  DistanceFieldOptions one;
  one.chunk_vertices = sector.vertices.size();
  DistanceFieldOptions chunked;
  chunked.chunk_vertices = 977;
  const auto a = ComputeDistanceField(*model, sector, one);
  const auto b = ComputeDistanceField(*model, sector, chunked);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->values, b->values);
  EXPECT_EQ(a->stats.count, sector.vertices.size());
  EXPECT_EQ(a->stats.histogram, b->stats.histogram);
  EXPECT_EQ(a->stats.percentiles, b->stats.percentiles);
  EXPECT_DOUBLE_EQ(a->stats.mean, b->stats.mean);
  for (std::size_t i = 0; i < sector.vertices.size(); ++i)
    ASSERT_NEAR(a->values[i], sector.vertices[i][2], kTolerance);
  EXPECT_NEAR(a->stats.min, 0.01, 1e-4);
  EXPECT_NEAR(a->stats.max, 0.03, 1e-4);
}

TEST(DistanceAccumulator, StatisticsAndHistogram) {
  HistogramBins bins{-1, 1, 4};
  DistanceAccumulator acc(bins);
  std::vector<double> values;
  for (int i = 0; i <= 1000; ++i)
    values.push_back(-1.5 + 3.0 * i / 1000);  // −1.5 .. 1.5
  acc.Add(values);
  acc.Add(std::nan(""));
  const std::array<double, 3> percents{0, 50, 90};
  const DistanceStats s = acc.Finish(percents);
  EXPECT_EQ(s.count, 1001u);
  EXPECT_EQ(s.missing, 1u);
  EXPECT_DOUBLE_EQ(s.min, -1.5);
  EXPECT_DOUBLE_EQ(s.max, 1.5);
  EXPECT_NEAR(s.mean, 0, 1e-12);
  EXPECT_NEAR(s.mean_abs, 0.75, 2e-3);
  EXPECT_EQ(s.below, 167u);  // −1.5 .. −1.002
  EXPECT_EQ(s.above, 167u);  // 1.002 .. 1.5
  EXPECT_EQ(s.histogram, (std::vector<std::uint64_t>{167, 166, 167, 167}));
  ASSERT_EQ(s.percentiles.size(), 3u);
  EXPECT_DOUBLE_EQ(s.percentiles[0].second, -1.5);
  EXPECT_NEAR(s.percentiles[1].second, 0, 1e-5);
  EXPECT_NEAR(s.percentiles[2].second, 1.2, 1.2 * 1e-3);
  // Merging two halves gives the same.
  DistanceAccumulator first(bins), second(bins);
  first.Add(std::span(values).first(400));
  second.Add(std::span(values).subspan(400));
  second.Add(std::nan(""));
  first.Merge(second);
  const DistanceStats m = first.Finish(percents);
  EXPECT_EQ(m.histogram, s.histogram);
  EXPECT_EQ(m.percentiles, s.percentiles);
  EXPECT_EQ(m.missing, 1u);
  EXPECT_DOUBLE_EQ(m.min, s.min);
  EXPECT_FALSE(DistanceAccumulator::Check({1, 1, 4}).ok());
  EXPECT_FALSE(DistanceAccumulator::Check({0, 1, 0}).ok());
}

}  // namespace
}  // namespace asbuilt
