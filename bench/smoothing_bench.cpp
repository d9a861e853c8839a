// asbuilt_bench_smoothing [--columns C] [--rows R] [--threads N] [--dir D] [--no-pcl]: speed and
// accuracy of `smooth` (Tukey, Lorentzian, least squares) and `normals` against PCL's
// MovingLeastSquares and NormalEstimationOMP on the same points, in the same run (issue 8's
// targets).
//
// The scene is the analytic scan of the algorithm tests (tests/support/analytic_scan.hpp: a
// floor, a 6 m cylinder wall all round, a 0.4 m pipe across the azimuth wrap) with 1 mm range
// noise, 1 % outliers and mixed pixels at half the pipe's silhouette, so every point has an exact
// true surface. asbuilt runs as a visitor job (read, decode, halo, visit, encode, commit) at tile
// 64; PCL runs in memory on the cloud of the same stored points (the kd-tree build counted, as
// MLS needs it), with a search radius chosen so that the median neighbourhood holds as many
// points as the asbuilt window (k × k). Printed as JSON lines:
//   - smooth_<estimator> / pcl_mls: points/s; RMS distance to the true surfaces over the
//     truth-clean points the method keeps (not flagged), and over EVERY point it outputs — for
//     asbuilt the cloud `export-points --layer smoothed` writes (flagged points left out), for
//     PCL MLS all of its output — as the RMS, the clipped RMS (each distance capped at
//     kClipDistance, so that a few far points count as wrong without swamping the figure) and
//     the median; the fraction of points kept; for asbuilt the injected outliers flagged;
//   - normals / pcl_normals: points/s; mean and 95th-percentile angle error on the floor, the
//     wall and the pipe;
//   - ratios: smooth_tukey over pcl_mls points/s (target ≥ 5 at equal or lower RMS, keeping
//     ≥ 95 %), normals over pcl_normals.
// Without PCL (tools/setup --bench installs it) the PCL lines say so and asbuilt is measured.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "algorithms/normals.hpp"
#include "algorithms/smoothing.hpp"
#include "engine/visit/visitor_job.hpp"
#include "storage/point_tile.hpp"
#include "tests/support/analytic_scan.hpp"

#ifdef ASBUILT_HAVE_PCL
#include <pcl/features/normal_3d_omp.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/surface/mls.h>
#endif

namespace {

using namespace asbuilt;
using testing::AnalyticCell;
using testing::AnalyticScanSpec;

double g_cpu_seconds = 0;  // of the last RunJob or timed PCL call

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Accuracy of a smoothed cloud against the truth: `position[i]` is where cell i's point ended
// (meaningful where kept[i]).
// The clipped RMS's cap: beyond 5 cm (50 σ of the scene's noise) a point is simply wrong.
constexpr double kClipDistance = 0.05;

struct Accuracy {
  double rms_clean = 0;  // truth-clean points kept
  double rms_kept = 0;   // every point kept (output)
  double clipped_rms_kept = 0, median_kept = 0;
  double kept = 0;  // fraction of the input points kept
  double outliers_flagged = 0;
};

Accuracy Measure(const std::vector<AnalyticCell>& truth, const std::vector<bool>& present,
                 const std::vector<bool>& kept,
                 const std::vector<std::array<double, 3>>& position) {
  Accuracy a;
  double clean_sum = 0, kept_sum = 0, clipped_sum = 0;
  std::size_t clean = 0, kept_count = 0, input = 0, outliers = 0, flagged = 0;
  std::vector<double> distances;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!present[i]) continue;
    ++input;
    if (truth[i].outlier) {
      ++outliers;
      flagged += !kept[i];
    }
    if (!kept[i]) continue;
    const double d = testing::DistanceToSurfaces(position[i]);
    kept_sum += d * d;
    clipped_sum += std::min(d, kClipDistance) * std::min(d, kClipDistance);
    distances.push_back(d);
    ++kept_count;
    if (truth[i].outlier || truth[i].mixed) continue;
    clean_sum += d * d;
    ++clean;
  }
  a.rms_clean = std::sqrt(clean_sum / std::max<std::size_t>(clean, 1));
  a.rms_kept = std::sqrt(kept_sum / std::max<std::size_t>(kept_count, 1));
  a.clipped_rms_kept = std::sqrt(clipped_sum / std::max<std::size_t>(kept_count, 1));
  if (!distances.empty()) {
    const auto middle = distances.begin() + static_cast<std::ptrdiff_t>(distances.size() / 2);
    std::nth_element(distances.begin(), middle, distances.end());
    a.median_kept = *middle;
  }
  a.kept = static_cast<double>(kept_count) / std::max<std::size_t>(input, 1);
  a.outliers_flagged = outliers ? static_cast<double>(flagged) / outliers : 0.0;
  return a;
}

void PrintSmoothing(const char* name, std::size_t points, double seconds, const Accuracy& a,
                    const char* extra = "") {
  std::printf(
      "{\"bench\": \"%s\", \"points\": %zu, \"seconds\": %.3f, \"cpu_seconds\": %.3f, "
      "\"points_per_s\": %.0f, \"rms_clean_mm\": %.4f, \"rms_kept_mm\": %.4f, "
      "\"clipped_rms_kept_mm\": %.4f, \"median_kept_mm\": %.4f, \"clip_mm\": %.0f, "
      "\"kept\": %.4f, \"outliers_flagged\": %.4f%s}\n",
      name, points, seconds, g_cpu_seconds, static_cast<double>(points) / seconds,
      a.rms_clean * 1e3, a.rms_kept * 1e3, a.clipped_rms_kept * 1e3, a.median_kept * 1e3,
      kClipDistance * 1e3, a.kept, a.outliers_flagged, extra);
  std::fflush(stdout);
}

// Angle errors (degrees) of estimated normals on each true surface.
struct NormalErrors {
  double mean[3] = {0, 0, 0}, p95[3] = {0, 0, 0};
};

NormalErrors MeasureNormals(const std::vector<AnalyticCell>& truth,
                            const std::vector<bool>& estimated,
                            const std::vector<std::array<double, 3>>& positions,
                            const std::vector<std::array<double, 3>>& normals) {
  std::vector<double> errors[3];
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (!estimated[i] || truth[i].outlier || truth[i].mixed || truth[i].surface < 0) continue;
    const auto t = testing::TrueNormal(truth[i].surface, truth[i].truth);
    const auto& n = normals[i];
    const double norm = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(norm > 0)) continue;
    // Orientation aside (both face the scanner; PCL's is flipped towards the viewpoint too).
    const double cosine = std::abs(t[0] * n[0] + t[1] * n[1] + t[2] * n[2]) / norm;
    errors[truth[i].surface].push_back(std::acos(std::min(1.0, cosine)) * 180 / M_PI);
    (void)positions;
  }
  NormalErrors e;
  for (int s = 0; s < 3; ++s) {
    if (errors[s].empty()) continue;
    double sum = 0;
    for (double x : errors[s])
      sum += x;
    e.mean[s] = sum / errors[s].size();
    const auto at = errors[s].begin() + static_cast<std::ptrdiff_t>(0.95 * errors[s].size());
    std::nth_element(errors[s].begin(), at, errors[s].end());
    e.p95[s] = *at;
  }
  return e;
}

void PrintNormals(const char* name, std::size_t points, double seconds, const NormalErrors& e,
                  const char* extra = "") {
  std::printf(
      "{\"bench\": \"%s\", \"points\": %zu, \"seconds\": %.3f, \"cpu_seconds\": %.3f, "
      "\"points_per_s\": %.0f, \"floor_mean_deg\": %.3f, \"floor_p95_deg\": %.3f, "
      "\"wall_mean_deg\": %.3f, "
      "\"wall_p95_deg\": %.3f, \"pipe_mean_deg\": %.3f, \"pipe_p95_deg\": %.3f%s}\n",
      name, points, seconds, g_cpu_seconds, static_cast<double>(points) / seconds, e.mean[0],
      e.p95[0], e.mean[1], e.p95[1], e.mean[2], e.p95[2], extra);
  std::fflush(stdout);
}

// CPU seconds (user + system, every thread) of this process so far: on a shared machine a
// steadier measure of work than the wall clock.
double CpuSeconds() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_utime.tv_sec + usage.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
}

Result<double> RunJob(const std::string& archive, const Visitor& visitor, unsigned threads) {
  VisitorJobOptions job;
  job.archive = archive;
  job.threads = threads;
  job.progress = ProgressMode::kNone;
  const double cpu = CpuSeconds();
  const auto start = std::chrono::steady_clock::now();
  ASBUILT_RETURN_IF_ERROR(RunVisitorJob(job, {&visitor}, nullptr).status());
  const double seconds = Seconds(start);
  g_cpu_seconds = CpuSeconds() - cpu;
  return seconds;
}

}  // namespace

int main(int argc, char** argv) {
  AnalyticScanSpec spec;
  spec.columns = 1440;
  spec.rows = 480;
  spec.outlier_probability = 0.01;
  spec.mixed_probability = 0.5;
  unsigned threads = 2;
  bool with_pcl = true;
  int window = 7, normals_window = 5;
  std::filesystem::path dir = std::filesystem::temp_directory_path();
  for (int i = 1; i < argc; ++i) {
    auto next = [&] { return i + 1 < argc ? std::string(argv[++i]) : std::string(); };
    if (std::strcmp(argv[i], "--columns") == 0)
      spec.columns = static_cast<std::uint32_t>(std::stoul(next()));
    else if (std::strcmp(argv[i], "--rows") == 0)
      spec.rows = static_cast<std::uint32_t>(std::stoul(next()));
    else if (std::strcmp(argv[i], "--threads") == 0)
      threads = static_cast<unsigned>(std::stoul(next()));
    else if (std::strcmp(argv[i], "--dir") == 0)
      dir = next();
    else if (std::strcmp(argv[i], "--no-pcl") == 0)
      with_pcl = false;
    else {
      std::fprintf(stderr,
                   "usage: asbuilt_bench_smoothing [--columns C] [--rows R] [--threads N] "
                   "[--dir D] [--no-pcl]\n");
      return 1;
    }
  }
  namespace fs = std::filesystem;
  const fs::path work = dir / ("asbuilt_bench_smoothing_" + std::to_string(::getpid()));
  fs::create_directories(work);
  const std::string archive = (work / "a").string();
  const auto truth = testing::MakeAnalyticScan(spec);
  testing::IngestAnalyticScan((work / "s.ptx").string(), archive, spec, truth, 64);
  fs::remove(work / "s.ptx");

  int exit_code = 0;
  std::vector<bool> present;
  std::vector<std::array<double, 3>> stored;
  double tukey_rate = 0;
  Accuracy tukey_accuracy;
  const RobustEstimator estimators[3] = {RobustEstimator::kTukey, RobustEstimator::kLorentzian,
                                         RobustEstimator::kLeastSquares};
  const char* names[3] = {"smooth_tukey", "smooth_lorentz", "smooth_ls"};
  double rates[3] = {0, 0, 0};
  for (int e = 0; e < 3; ++e) {
    SmoothingOptions options;
    options.estimator = estimators[e];
    options.window = window;
    const auto seconds = RunJob(archive, SmoothVisitor(options), threads);
    if (!seconds.ok()) {
      std::fprintf(stderr, "%s: %s\n", names[e], seconds.status().ToString().c_str());
      exit_code = 3;
      continue;
    }
    const auto cells = testing::ReadLayerCells(archive, "smoothed", "displacement");
    present = cells.present;
    stored = cells.points;
    std::vector<bool> kept(truth.size(), false);
    std::vector<std::array<double, 3>> position(truth.size());
    std::size_t points = 0;
    for (std::size_t i = 0; i < truth.size(); ++i) {
      if (!cells.present[i]) continue;
      ++points;
      kept[i] = !(cells.flags[i] & kFlagOutlier);
      for (int k = 0; k < 3; ++k)
        position[i][k] = cells.points[i][k] + cells.values[3 * i + k];
    }
    const Accuracy accuracy = Measure(truth, present, kept, position);
    char extra[96];
    std::snprintf(extra, sizeof extra, ", \"window\": %d, \"threads\": %u", window, threads);
    PrintSmoothing(names[e], points, *seconds, accuracy, extra);
    rates[e] = static_cast<double>(points) / *seconds;
    if (e == 0) {
      tukey_rate = rates[e];
      tukey_accuracy = accuracy;
    }
  }
  std::printf("{\"bench\": \"tukey_vs_lorentz\", \"speedup\": %.3f, \"paper\": 1.4}\n",
              rates[1] > 0 ? rates[0] / rates[1] : 0.0);
  // The raw points' accuracy: what smoothing has to improve on.
  {
    std::vector<bool> kept(present);
    PrintSmoothing("raw", stored.size(), 1.0, Measure(truth, present, kept, stored));
  }

  double normals_rate = 0;
  std::vector<bool> estimated;
  {
    const auto seconds = RunJob(archive, NormalsVisitor(normals_window), threads);
    if (seconds.ok()) {
      const auto cells = testing::ReadLayerCells(archive, "normals", "normal");
      std::vector<std::array<double, 3>> normals(truth.size());
      estimated.assign(truth.size(), false);
      std::size_t points = 0;
      for (std::size_t i = 0; i < truth.size(); ++i) {
        if (!cells.present[i]) continue;
        ++points;
        for (int k = 0; k < 3; ++k)
          normals[i][k] = cells.values[3 * i + k];
        estimated[i] = true;
      }
      char extra[64];
      std::snprintf(extra, sizeof extra, ", \"window\": %d", normals_window);
      PrintNormals("normals", points, *seconds,
                   MeasureNormals(truth, estimated, cells.points, normals), extra);
      normals_rate = static_cast<double>(points) / *seconds;
    } else {
      std::fprintf(stderr, "normals: %s\n", seconds.status().ToString().c_str());
      exit_code = 3;
    }
  }

#ifdef ASBUILT_HAVE_PCL
  if (with_pcl) {
    // The cloud of the stored points, with each point's cell.
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    std::vector<std::size_t> cell_of;
    for (std::size_t i = 0; i < truth.size(); ++i)
      if (present[i]) {
        cloud->push_back(pcl::PointXYZ(static_cast<float>(stored[i][0]),
                                       static_cast<float>(stored[i][1]),
                                       static_cast<float>(stored[i][2])));
        cell_of.push_back(i);
      }
    // The radius whose median neighbourhood over a sample holds window² points (bisection).
    pcl::KdTreeFLANN<pcl::PointXYZ> tree;
    tree.setInputCloud(cloud);
    auto median_neighbours = [&](double radius) {
      std::vector<int> counts, indices;
      std::vector<float> distances;
      for (std::size_t i = 0; i < cloud->size();
           i += std::max<std::size_t>(1, cloud->size() / 2000))
        counts.push_back(tree.radiusSearch((*cloud)[i], radius, indices, distances));
      std::nth_element(counts.begin(), counts.begin() + counts.size() / 2, counts.end());
      return counts[counts.size() / 2];
    };
    auto radius_for = [&](int wanted) {
      double lo = 1e-4, hi = 1.0;
      for (int k = 0; k < 30; ++k) {
        const double mid = std::sqrt(lo * hi);
        (median_neighbours(mid) < wanted ? lo : hi) = mid;
      }
      return hi;
    };
    const double radius = radius_for(window * window);
    const int neighbours = median_neighbours(radius);

    pcl::MovingLeastSquares<pcl::PointXYZ, pcl::PointXYZ> mls;
    mls.setInputCloud(cloud);
    mls.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    mls.setPolynomialOrder(2);
    mls.setSearchRadius(radius);
    mls.setNumberOfThreads(threads);
    pcl::PointCloud<pcl::PointXYZ> smoothed;
    const double cpu = CpuSeconds();
    const auto start = std::chrono::steady_clock::now();
    mls.process(smoothed);
    const double seconds = Seconds(start);
    g_cpu_seconds = CpuSeconds() - cpu;
    const auto indices = mls.getCorrespondingIndices();
    std::vector<bool> kept(truth.size(), false);
    std::vector<std::array<double, 3>> position(truth.size());
    for (std::size_t k = 0; k < smoothed.size(); ++k) {
      const std::size_t i = cell_of[static_cast<std::size_t>(indices->indices[k])];
      kept[i] = true;
      position[i] = {smoothed[k].x, smoothed[k].y, smoothed[k].z};
    }
    const Accuracy accuracy = Measure(truth, present, kept, position);
    char extra[160];
    std::snprintf(extra, sizeof extra,
                  ", \"radius_m\": %.5f, \"median_neighbours\": %d, \"threads\": %u, \"pcl\": "
                  "\"%s\"",
                  radius, neighbours, threads, PCL_VERSION_PRETTY);
    PrintSmoothing("pcl_mls", cloud->size(), seconds, accuracy, extra);
    const double pcl_rate = static_cast<double>(cloud->size()) / seconds;
    std::printf(
        "{\"bench\": \"tukey_vs_pcl_mls\", \"speed_ratio\": %.3f, \"target\": 5, "
        "\"rms_clean_ratio\": %.3f, \"clipped_rms_kept_ratio\": %.3f, "
        "\"median_kept_ratio\": %.3f, \"tukey_kept\": %.4f}\n",
        tukey_rate / pcl_rate, tukey_accuracy.rms_clean / accuracy.rms_clean,
        tukey_accuracy.clipped_rms_kept / accuracy.clipped_rms_kept,
        tukey_accuracy.median_kept / accuracy.median_kept, tukey_accuracy.kept);

    // Normals: PCL's k nearest neighbours, k = the asbuilt window's cell count.
    pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> estimation(static_cast<int>(threads));
    estimation.setInputCloud(cloud);
    estimation.setSearchMethod(
        pcl::search::KdTree<pcl::PointXYZ>::Ptr(new pcl::search::KdTree<pcl::PointXYZ>));
    estimation.setKSearch(normals_window * normals_window);
    estimation.setViewPoint(0, 0, 0);
    pcl::PointCloud<pcl::Normal> normals;
    const double normals_cpu = CpuSeconds();
    const auto normals_start = std::chrono::steady_clock::now();
    estimation.compute(normals);
    const double normals_seconds = Seconds(normals_start);
    g_cpu_seconds = CpuSeconds() - normals_cpu;
    std::vector<bool> pcl_estimated(truth.size(), false);
    std::vector<std::array<double, 3>> pcl_normals(truth.size());
    for (std::size_t k = 0; k < normals.size(); ++k) {
      const std::size_t i = cell_of[k];
      if (!std::isfinite(normals[k].normal_x)) continue;
      pcl_estimated[i] = true;
      pcl_normals[i] = {normals[k].normal_x, normals[k].normal_y, normals[k].normal_z};
    }
    char normals_extra[64];
    std::snprintf(normals_extra, sizeof normals_extra, ", \"k\": %d",
                  normals_window * normals_window);
    PrintNormals("pcl_normals", cloud->size(), normals_seconds,
                 MeasureNormals(truth, pcl_estimated, stored, pcl_normals), normals_extra);
    std::printf("{\"bench\": \"normals_vs_pcl\", \"speed_ratio\": %.3f}\n",
                normals_rate / (static_cast<double>(cloud->size()) / normals_seconds));
  }
#else
  std::printf("{\"bench\": \"pcl_mls\", \"skipped\": \"PCL not found at build time\"}\n");
  (void)tukey_rate;
  (void)with_pcl;
  (void)normals_rate;
#endif
  fs::remove_all(work);
  return exit_code;
}
