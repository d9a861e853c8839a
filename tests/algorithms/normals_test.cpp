// The `normals` visitor (seed 001 §4.3.1) on analytic surfaces with known truth.
#include "algorithms/normals.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>

#include "engine/visit/visitor_job.hpp"
#include "tests/support/analytic_scan.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::AnalyticCell;

double Percentile(std::vector<double> values, double p) {
  std::sort(values.begin(), values.end());
  return values[static_cast<std::size_t>(p * static_cast<double>(values.size() - 1))];
}

TEST(EstimateNormal, PlaneGivesItsNormalTowardsTheViewpointAndFullConfidence) {
  std::vector<std::array<double, 3>> points;
  for (int i = -2; i <= 2; ++i)
    for (int j = -2; j <= 2; ++j)
      points.push_back({0.1 * i, 0.1 * j, 3.0});
  const auto up = EstimateNormal(points, {0, 0, 3}, {0, 0, 0});
  ASSERT_TRUE(up.estimated);
  EXPECT_NEAR(up.normal[2], -1.0, 1e-12);  // faces the origin below
  EXPECT_NEAR(up.confidence, 1.0, 1e-12);
  const auto down = EstimateNormal(points, {0, 0, 3}, {0, 0, 10});
  EXPECT_NEAR(down.normal[2], 1.0, 1e-12);
  // Isotropic scatter: λ1 = λ2 = λ3, k_p = 0.
  const std::vector<std::array<double, 3>> cube{{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                                {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  EXPECT_NEAR(EstimateNormal(cube, {0, 0, 0}, {5, 5, 5}).confidence, 0.0, 1e-12);
  EXPECT_FALSE(EstimateNormal(std::span(points).first(2), {0, 0, 3}, {0, 0, 0}).estimated);
}

// 1 % outliers (range anywhere in 0.6–10 m) and mixed pixels at the pipe's silhouette: a 5 × 5
// window holds an outlier around a fifth of the time, and without the distance gate its PCA
// normal is off by tens of degrees (a mean of ~11° on the floor). With it the clean points of
// the floor and the wall stay within 2° but for a few at most.
TEST(Normals, OutliersInTheWindowDoNotTiltTheNormal) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  spec.outlier_probability = 0.01;
  spec.mixed_probability = 0.5;
  const auto truth = testing::MakeAnalyticScan(spec);
  std::size_t outliers = 0;
  for (const auto& cell : truth)
    outliers += cell.outlier;
  ASSERT_GT(outliers, 300u);
  testing::IngestAnalyticScan(dir.Sub("s.ptx"), dir.Sub("a"), spec, truth, 32);
  NormalsVisitor visitor(5);
  VisitorJobOptions job;
  job.archive = dir.Sub("a");
  job.progress = ProgressMode::kNone;
  job.memory_bytes = 64u << 20;
  ASSERT_TRUE(RunVisitorJob(job, {&visitor}, nullptr).ok());
  const auto normals = testing::ReadLayerCells(dir.Sub("a"), "normals", "normal");
  const std::uint32_t rows = spec.rows, columns = spec.columns;
  std::vector<double> angles[2];
  for (std::uint32_t c = 0; c < columns; ++c)
    for (std::uint32_t r = 2; r + 2 < rows; ++r) {
      const std::size_t i = std::size_t{c} * rows + r;
      const int surface = truth[i].surface;
      if ((surface != testing::kFloor && surface != testing::kWall) || truth[i].outlier ||
          truth[i].mixed || !normals.present[i])
        continue;
      bool interior = true;  // the window on one surface (outlier cells included)
      for (int dc = -2; dc <= 2 && interior; ++dc)
        for (int dr = -2; dr <= 2 && interior; ++dr)
          interior =
              truth[std::size_t{(c + columns + dc) % columns} * rows + r + dr].surface == surface;
      if (!interior) continue;
      const auto expected = testing::TrueNormal(surface, truth[i].truth);
      double dot = 0;
      for (int k = 0; k < 3; ++k)
        dot += expected[k] * normals.values[3 * i + k];
      angles[surface].push_back(std::acos(std::clamp(dot, -1.0, 1.0)) * 180 / std::numbers::pi);
    }
  for (int surface : {testing::kFloor, testing::kWall}) {
    ASSERT_GT(angles[surface].size(), 1000u) << surface;
    std::printf("surface %d with outliers: %zu points, mean %.3f deg, p99 %.3f deg\n", surface,
                angles[surface].size(),
                std::accumulate(angles[surface].begin(), angles[surface].end(), 0.0) /
                    static_cast<double>(angles[surface].size()),
                Percentile(angles[surface], 0.99));
    EXPECT_LE(Percentile(angles[surface], 0.99), 2.0) << surface;
  }
}

TEST(Normals, WithinTwoDegreesOnPlanesAndLargeCylindersWithHighPlanarity) {
  testing::TempDir dir;
  testing::AnalyticScanSpec spec;
  spec.noise = 0.0005;
  const auto truth = testing::MakeAnalyticScan(spec);
  testing::IngestAnalyticScan(dir.Sub("s.ptx"), dir.Sub("a"), spec, truth, 32);
  NormalsVisitor visitor(5);
  VisitorJobOptions job;
  job.archive = dir.Sub("a");
  job.progress = ProgressMode::kNone;
  job.memory_bytes = 64u << 20;
  ASSERT_TRUE(RunVisitorJob(job, {&visitor}, nullptr).ok());
  const auto normals = testing::ReadLayerCells(dir.Sub("a"), "normals", "normal");
  const auto confidence = testing::ReadLayerCells(dir.Sub("a"), "normals", "confidence");
  // Interior points: the whole 5 × 5 window on the same surface (creases and silhouettes make
  // no single truth).
  const std::uint32_t rows = spec.rows, columns = spec.columns;
  std::vector<double> angles[3];
  std::vector<double> plane_confidence;
  for (std::uint32_t c = 0; c < columns; ++c)
    for (std::uint32_t r = 2; r + 2 < rows; ++r) {
      const std::size_t i = std::size_t{c} * rows + r;
      const int surface = truth[i].surface;
      if (surface == testing::kNoSurface || !normals.present[i]) continue;
      bool interior = true;
      for (int dc = -2; dc <= 2 && interior; ++dc)
        for (int dr = -2; dr <= 2 && interior; ++dr)
          interior =
              truth[std::size_t{(c + columns + dc) % columns} * rows + r + dr].surface == surface;
      if (!interior) continue;
      const auto expected = testing::TrueNormal(surface, truth[i].truth);
      // On the small pipe (radius 0.4 m, the 5 × 5 window spans ~0.2 m and ±18° of its arc)
      // only up to 45° incidence: foreshortening makes the window's arc lopsided and its PCA
      // normal is the normal of the arc's centroid, not of the point. The wall (radius 6 m)
      // and the floor are checked everywhere.
      const auto& p = truth[i].truth;
      const double cos_incidence = -(expected[0] * p[0] + expected[1] * p[1] + expected[2] * p[2]) /
                                   std::hypot(p[0], p[1], p[2]);
      if (surface == testing::kPipe && cos_incidence < std::cos(45 * std::numbers::pi / 180))
        continue;
      double dot = 0;
      for (int k = 0; k < 3; ++k)
        dot += expected[k] * normals.values[3 * i + k];
      angles[surface].push_back(std::acos(std::clamp(dot, -1.0, 1.0)) * 180 / std::numbers::pi);
      if (surface == testing::kFloor) plane_confidence.push_back(confidence.values[i]);
    }
  for (int surface : {testing::kFloor, testing::kWall, testing::kPipe}) {
    ASSERT_GT(angles[surface].size(), 300u) << surface;
    const double p99 = Percentile(angles[surface], 0.99);
    const double worst = Percentile(angles[surface], 1.0);
    std::printf("surface %d: %zu points, median %.3f deg, p99 %.3f deg, max %.3f deg\n", surface,
                angles[surface].size(), Percentile(angles[surface], 0.5), p99, worst);
    if (surface == testing::kPipe)
      EXPECT_LE(Percentile(angles[surface], 0.5), 1.0);  // radius only ~2 window footprints
    else
      EXPECT_LE(worst, 2.0) << surface;  // the floor and the wall (radius 6 m, 14 footprints)
  }
  EXPECT_GE(Percentile(plane_confidence, 0.0), 0.95);
}

TEST(Normals, FactoryValidatesParameters) {
  EXPECT_TRUE(MakeVisitor(NormalsVisitorEntry(), {{"window", "7"}}).ok());
  EXPECT_FALSE(MakeVisitor(NormalsVisitorEntry(), {{"window", "6"}}).ok());
  EXPECT_FALSE(MakeVisitor(NormalsVisitorEntry(), {{"estimator", "tukey"}}).ok());
}

}  // namespace
}  // namespace asbuilt
