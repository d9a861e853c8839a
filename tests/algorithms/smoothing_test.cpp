// The `smooth` visitor (seed 000 §4.1) on analytic surfaces with known truth.
#include "algorithms/smoothing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "algorithms/normals.hpp"
#include "engine/visit/scheduler.hpp"
#include "engine/visit/visitor_job.hpp"
#include "tests/support/analytic_scan.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt {
namespace {

using testing::AnalyticCell;
using testing::AnalyticScanSpec;
using testing::TempDir;

Status Smooth(const std::string& archive, const SmoothingOptions& options,
              const std::atomic<bool>* cancel = nullptr) {
  SmoothVisitor visitor(options);
  VisitorJobOptions job;
  job.archive = archive;
  job.threads = 2;
  job.memory_bytes = 64u << 20;
  job.progress = ProgressMode::kNone;
  return RunVisitorJob(job, {&visitor}, cancel).status();
}

struct Quality {
  double rms = 0;               // over truth-clean points: distance to the true surfaces
  double outliers_flagged = 0;  // fraction of injected outliers flagged
  double false_flags = 0;       // fraction of truth-clean points flagged
};

Quality Measure(const std::string& archive, const std::vector<AnalyticCell>& truth) {
  const auto cells = testing::ReadLayerCells(archive, "smoothed", "displacement");
  Quality q;
  std::size_t clean = 0, outliers = 0, flagged_outliers = 0, false_flags = 0;
  double sum = 0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!cells.present[i]) continue;
    const bool flagged = cells.flags[i] & kFlagOutlier;
    if (truth[i].outlier) {
      ++outliers;
      flagged_outliers += flagged;
    }
    if (truth[i].outlier || truth[i].mixed) continue;
    ++clean;
    false_flags += flagged;
    std::array<double, 3> p = cells.points[i];
    for (int k = 0; k < 3; ++k)
      p[k] += cells.values[3 * i + k];
    const double d = testing::DistanceToSurfaces(p);
    sum += d * d;
  }
  q.rms = std::sqrt(sum / static_cast<double>(clean));
  q.outliers_flagged = outliers ? static_cast<double>(flagged_outliers) / outliers : 1.0;
  q.false_flags = static_cast<double>(false_flags) / static_cast<double>(clean);
  return q;
}

double RawRms(const std::vector<AnalyticCell>& truth) {
  double sum = 0;
  std::size_t n = 0;
  for (const AnalyticCell& cell : truth) {
    if (!cell.returned || cell.outlier || cell.mixed) continue;
    const double d = testing::DistanceToSurfaces(cell.measured);
    sum += d * d;
    ++n;
  }
  return std::sqrt(sum / static_cast<double>(n));
}

TEST(MovingSurface, RecoversAPlaneThroughAGrossOutlierWithTukeyButNotLeastSquares) {
  // 7 × 7 points on the plane z = 5 + 0.1·x seen from the origin, q 3 cm off the plane, and one
  // neighbour 0.3 m off it.
  std::vector<std::array<double, 3>> window;
  for (int i = -3; i <= 3; ++i)
    for (int j = -3; j <= 3; ++j) {
      const double x = 0.05 * i, y = 0.05 * j;
      window.push_back({x, y, 5 + 0.1 * x + ((i + j) % 2 ? 2e-4 : -2e-4)});
    }
  window[24][2] += 0.03;  // q, the centre
  window[10][2] += 0.3;
  const auto q = window[24];
  SurfaceFitScratch scratch;
  SmoothingOptions tukey;
  const SurfaceFit robust = FitMovingSurface(q, window, tukey, 5e-5, scratch);
  ASSERT_TRUE(robust.fitted);
  // q lies 3 cm beyond the plane along z, 3 cm / √1.01 along the plane's normal (the fitting
  // frame's axis, oriented away from the scanner): the fit says so, and flags it.
  const double expected = -0.03 / std::sqrt(1.01);
  EXPECT_NEAR(robust.height, expected, 1e-3);
  EXPECT_TRUE(robust.outlier);
  SmoothingOptions ls = tukey;
  ls.estimator = RobustEstimator::kLeastSquares;
  ls.sigma_spatial = 10;  // no spatial down-weighting: the outlier pulls the plane
  const SurfaceFit plain = FitMovingSurface(q, window, ls, 5e-5, scratch);
  tukey.sigma_spatial = 10;
  const SurfaceFit robust_wide = FitMovingSurface(q, window, tukey, 5e-5, scratch);
  EXPECT_LT(std::abs(robust_wide.height - expected), 1e-3);
  EXPECT_GT(std::abs(plain.height - expected), std::abs(robust_wide.height - expected));
  // Too few neighbours: nothing fitted.
  EXPECT_FALSE(FitMovingSurface(q, std::span(window).first(2), tukey, 5e-5, scratch).fitted);
}

// One contaminated scene, all three estimators: Tukey is closer to the truth than the raw points
// and than least squares, and flags the injected outliers with few false flags.
TEST(Smoothing, TukeyBeatsRawAndLeastSquaresAndFlagsOutliers) {
  TempDir dir;
  AnalyticScanSpec spec;
  spec.columns = 300;
  spec.rows = 100;
  spec.outlier_probability = 0.01;
  spec.mixed_probability = 0.5;
  const auto truth = testing::MakeAnalyticScan(spec);
  std::size_t outliers = 0, mixed = 0;
  for (const AnalyticCell& cell : truth) {
    outliers += cell.outlier;
    mixed += cell.mixed;
  }
  ASSERT_GT(outliers, 200u);
  ASSERT_GT(mixed, 100u);
  std::map<RobustEstimator, Quality> quality;
  for (RobustEstimator estimator :
       {RobustEstimator::kTukey, RobustEstimator::kLorentzian, RobustEstimator::kLeastSquares}) {
    const std::string archive = dir.Sub("a" + std::to_string(static_cast<int>(estimator)));
    testing::IngestAnalyticScan(dir.Sub("s.ptx"), archive, spec, truth, 32);
    SmoothingOptions options;
    options.estimator = estimator;
    ASSERT_TRUE(Smooth(archive, options).ok());
    quality[estimator] = Measure(archive, truth);
  }
  const double raw = RawRms(truth);
  const Quality& tukey = quality[RobustEstimator::kTukey];
  const Quality& lorentz = quality[RobustEstimator::kLorentzian];
  const Quality& ls = quality[RobustEstimator::kLeastSquares];
  std::printf(
      "rms raw %.3f mm, tukey %.3f mm, lorentz %.3f mm, ls %.3f mm; tukey flags %.1f %% "
      "of outliers, %.2f %% false; ls flags %.1f %%\n",
      raw * 1e3, tukey.rms * 1e3, lorentz.rms * 1e3, ls.rms * 1e3, 100 * tukey.outliers_flagged,
      100 * tukey.false_flags, 100 * ls.outliers_flagged);
  EXPECT_LT(tukey.rms, raw);
  EXPECT_LT(tukey.rms, ls.rms);
  EXPECT_GE(tukey.outliers_flagged, 0.90);
  EXPECT_LE(tukey.false_flags, 0.02);
}

TEST(Smoothing, CleanSurfacesGetFewFalseFlags) {
  TempDir dir;
  AnalyticScanSpec spec;
  spec.columns = 240;
  spec.rows = 80;
  const auto truth = testing::MakeAnalyticScan(spec);
  testing::IngestAnalyticScan(dir.Sub("s.ptx"), dir.Sub("a"), spec, truth, 32);
  ASSERT_TRUE(Smooth(dir.Sub("a"), {}).ok());
  const Quality q = Measure(dir.Sub("a"), truth);
  EXPECT_LE(q.false_flags, 0.02);
  EXPECT_LT(q.rms, RawRms(truth));
}

// Tile sizes 7 (the last tile column of the wrap is 1 cell wide), 16 and 60 (one tile column, its
// own wrap neighbour): the layers agree bit for bit, so halos and the wrap are right.
TEST(Smoothing, ResultsDoNotDependOnTheTileSize) {
  TempDir dir;
  AnalyticScanSpec spec;
  spec.columns = 120;
  spec.rows = 40;
  spec.outlier_probability = 0.01;
  spec.mixed_probability = 0.5;
  const auto truth = testing::MakeAnalyticScan(spec);
  std::vector<testing::LayerCells> results, normals;
  for (std::uint32_t tile : {7u, 16u, 120u}) {
    const std::string archive = dir.Sub("a" + std::to_string(tile));
    testing::IngestAnalyticScan(dir.Sub("s.ptx"), archive, spec, truth, tile);
    SmoothVisitor smooth({});
    NormalsVisitor normal(5);
    VisitorJobOptions job;
    job.archive = archive;
    job.progress = ProgressMode::kNone;
    job.memory_bytes = 64u << 20;
    auto report = RunVisitorJob(job, {&smooth, &normal}, nullptr);  // fused
    ASSERT_TRUE(report.ok()) << report.status().ToString();
    ASSERT_TRUE(report->scans[0].scan.azimuth_wraps);
    results.push_back(testing::ReadLayerCells(archive, "smoothed", "displacement"));
    normals.push_back(testing::ReadLayerCells(archive, "normals", "normal"));
  }
  for (std::size_t i = 1; i < results.size(); ++i) {
    EXPECT_EQ(results[i].present, results[0].present);
    EXPECT_EQ(results[i].values, results[0].values);
    EXPECT_EQ(results[i].flags, results[0].flags);
    EXPECT_EQ(normals[i].values, normals[0].values);
  }
}

TEST(Smoothing, ResumeAfterCancelEqualsAnUninterruptedRun) {
  TempDir dir;
  AnalyticScanSpec spec;
  spec.columns = 120;
  spec.rows = 40;
  spec.outlier_probability = 0.01;
  const auto truth = testing::MakeAnalyticScan(spec);
  testing::IngestAnalyticScan(dir.Sub("s.ptx"), dir.Sub("whole"), spec, truth, 8);
  testing::IngestAnalyticScan(dir.Sub("s.ptx"), dir.Sub("resumed"), spec, truth, 8);
  ASSERT_TRUE(Smooth(dir.Sub("whole"), {}).ok());
  std::atomic<bool> cancel{true};  // cancelled before the first tile: nothing done
  EXPECT_EQ(Smooth(dir.Sub("resumed"), {}, &cancel).code(), StatusCode::kCancelled);
  // Cancel part-way: a visitor that raises the flag while the pass runs.
  {
    auto store = std::move(OpenArchive(dir.Sub("resumed"), {}).value());
    auto snapshot = std::move(store->Snapshot().value());
    const ScanInfo scan = ReadScans(snapshot).value().at(0);
    snapshot = std::move(store->Snapshot().value());
    cancel = false;
    struct Canceller final : public Visitor {
      SmoothVisitor inner{SmoothingOptions{}};
      std::atomic<bool>* flag = nullptr;
      mutable std::atomic<int> visits{0};
      std::string name() const override { return inner.name(); }
      std::string parameters() const override { return inner.parameters(); }
      std::string output() const override { return inner.output(); }
      int halo() const override { return 1; }
      Status Visit(TileContext& context) const override {
        if (++visits == 12) flag->store(true);
        return inner.Visit(context);
      }
    } canceller;
    canceller.flag = &cancel;
    SchedulerOptions options;
    options.cancel = &cancel;
    options.memory_bytes = 64u << 20;
    { ReadSnapshot closed = std::move(snapshot); }
    auto stats = RunVisitors(*store, scan, {&canceller}, options);
    EXPECT_EQ(stats.status().code(), StatusCode::kCancelled);
  }
  ASSERT_TRUE(Smooth(dir.Sub("resumed"), {}).ok());
  const auto whole = testing::ReadLayerCells(dir.Sub("whole"), "smoothed", "displacement");
  const auto resumed = testing::ReadLayerCells(dir.Sub("resumed"), "smoothed", "displacement");
  EXPECT_EQ(whole.values, resumed.values);
  EXPECT_EQ(whole.flags, resumed.flags);
}

TEST(Smoothing, FactoryValidatesParameters) {
  EXPECT_TRUE(MakeVisitor(SmoothVisitorEntry(), {{"estimator", "lorentz"}, {"window", "5"}}).ok());
  EXPECT_FALSE(MakeVisitor(SmoothVisitorEntry(), {{"window", "4"}}).ok());
  EXPECT_FALSE(MakeVisitor(SmoothVisitorEntry(), {{"estimator", "median"}}).ok());
  EXPECT_FALSE(MakeVisitor(SmoothVisitorEntry(), {{"colour", "red"}}).ok());
  ScanInfo scan;
  scan.tile_size = 4;
  SmoothingOptions wide;
  wide.window = 11;
  EXPECT_EQ(SmoothVisitor(wide).CheckScan(scan).code(), StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace asbuilt
