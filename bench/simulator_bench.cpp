// End-to-end benchmark of the scanner simulator (asbuilt_bench_simulator). Prints JSON lines:
//   {"bench":"simulator_stream",...}  time and peak RSS to stream one scan of --points cells
//                                     (default 100 M) of pipe-rack as PTX to /dev/null
//   {"bench":"simulator_rays",...}    nearest-hit rays/s of each built-in scene (ray casting only),
//                                     and the ratio to brute force (every object per ray)
//   {"bench":"simulator_points",...}  points/s of the whole pipeline (cast, beam model, PTX text
//                                     to /dev/null) for each built-in scene
// Options: --points N (stream size), --rays N (rays per scene, default 2 M), --threads T
// (default 2, the reference machine), --skip-stream. The stream runs first so that the peak RSS
// (getrusage, a process-wide maximum) is its own.
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>
#include <sys/resource.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "tools/simulator/builtin_scenes.hpp"
#include "tools/simulator/byte_sink.hpp"
#include "tools/simulator/simulator.hpp"

namespace {

using namespace asbuilt::sim;
using Clock = std::chrono::steady_clock;

double Seconds(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double PeakRssMiB() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux reports KiB
}

// A grid of about `cells` cells over the default 360° × 150° field (2.4 columns per row).
ScannerSettings GridOf(double cells) {
  ScannerSettings settings;
  settings.rows = static_cast<std::uint32_t>(std::max(1.0, std::round(std::sqrt(cells / 2.4))));
  settings.columns = static_cast<std::uint32_t>(std::max(1.0, std::round(cells / settings.rows)));
  return settings;
}

bool Fail(const asbuilt::Status& status) {
  std::fprintf(stderr, "asbuilt_bench_simulator: %s\n", status.ToString().c_str());
  return false;
}

bool StreamBench(double points, unsigned threads) {
  auto scene = BuiltinScene("pipe-rack");
  if (!scene.ok()) return Fail(scene.status());
  auto stations = PlaceStations(*scene, 1, GridOf(points));
  if (!stations.ok()) return Fail(stations.status());
  auto sink = FileSink::Open("/dev/null");
  if (!sink.ok()) return Fail(sink.status());
  oneapi::tbb::task_arena arena(static_cast<int>(threads));
  const auto start = Clock::now();
  asbuilt::Result<std::vector<StationStats>> stats = asbuilt::Status::Internal("not run");
  arena.execute([&] { stats = Simulate(*scene, *stations, SimulationOptions{}, **sink, nullptr); });
  if (!stats.ok()) return Fail(stats.status());
  if (auto closed = (*sink)->Close(); !closed.ok()) return Fail(closed);
  const double seconds = Seconds(start);
  const std::uint64_t cells = (*stats)[0].cells;
  std::printf(
      "{\"bench\":\"simulator_stream\",\"scene\":\"pipe-rack\",\"threads\":%u,\"columns\":%u,"
      "\"rows\":%u,\"points\":%llu,\"bytes\":%llu,\"seconds\":%.3f,\"points_per_s\":%.0f,"
      "\"peak_rss_mib\":%.1f}\n",
      threads, (*stations)[0].scanner.columns, (*stations)[0].scanner.rows,
      static_cast<unsigned long long>(cells),
      static_cast<unsigned long long>((*sink)->bytes_written()), seconds, cells / seconds,
      PeakRssMiB());
  std::fflush(stdout);
  return true;
}

bool SceneBench(const std::string& name, double rays, unsigned threads) {
  auto scene = BuiltinScene(name);
  if (!scene.ok()) return Fail(scene.status());
  auto stations = PlaceStations(*scene, 1, GridOf(rays));
  if (!stations.ok()) return Fail(stations.status());
  const Station& station = (*stations)[0];
  oneapi::tbb::task_arena arena(static_cast<int>(threads));

  // Ray casting only: every beam of the grid, nearest hit within the maximum range.
  const auto build_start = Clock::now();
  const RayCaster caster(scene->objects);
  const double build_seconds = Seconds(build_start);
  const StationGrid grid(station);
  std::atomic<std::uint64_t> hits{0};
  const auto start = Clock::now();
  arena.execute([&] {
    oneapi::tbb::parallel_for(
        oneapi::tbb::blocked_range<std::uint32_t>(0, station.scanner.columns, 16),
        [&](const oneapi::tbb::blocked_range<std::uint32_t>& range) {
          std::uint64_t local = 0;
          CastResult hit;
          for (std::uint32_t c = range.begin(); c < range.end(); ++c)
            for (std::uint32_t r = 0; r < station.scanner.rows; ++r)
              local += caster.Cast({station.position, grid.WorldDirection(c, r)}, 1e-9,
                                   station.scanner.max_range_m, hit);
          hits += local;
        });
  });
  const double seconds = Seconds(start);
  const double cells = static_cast<double>(station.scanner.Cells());

  // Baseline in the same run: every object tested for every ray (no BVH), on every 97th column
  // (same threads) so that it stays short.
  std::atomic<std::uint64_t> baseline_rays{0};
  const auto baseline_start = Clock::now();
  arena.execute([&] {
    oneapi::tbb::parallel_for(
        oneapi::tbb::blocked_range<std::uint32_t>(0, station.scanner.columns, 97),
        [&](const oneapi::tbb::blocked_range<std::uint32_t>& range) {
          Hit hit;
          std::uint64_t local = 0;
          for (std::uint32_t c = range.begin(); c < range.end(); c += 97) {
            for (std::uint32_t r = 0; r < station.scanner.rows; ++r, ++local) {
              const Ray ray{station.position, grid.WorldDirection(c, r)};
              double nearest = station.scanner.max_range_m;
              for (const SceneObject& object : scene->objects)
                if (IntersectShape(object.shape, ray, 1e-9, nearest, hit)) nearest = hit.t;
            }
          }
          baseline_rays += local;
        });
  });
  const double baseline_rate = baseline_rays.load() / Seconds(baseline_start);
  std::printf(
      "{\"bench\":\"simulator_rays\",\"scene\":\"%s\",\"threads\":%u,\"objects\":%zu,"
      "\"bvh_nodes\":%zu,\"bvh_build_ms\":%.2f,\"rays\":%.0f,\"hit_fraction\":%.3f,"
      "\"seconds\":%.3f,\"rays_per_s\":%.0f,\"brute_force_rays_per_s\":%.0f,"
      "\"bvh_speedup\":%.1f}\n",
      name.c_str(), threads, scene->objects.size(), caster.bvh().node_count(), build_seconds * 1e3,
      cells, hits.load() / cells, seconds, cells / seconds, baseline_rate,
      cells / seconds / baseline_rate);

  // The whole pipeline into /dev/null.
  auto sink = FileSink::Open("/dev/null");
  if (!sink.ok()) return Fail(sink.status());
  const auto full_start = Clock::now();
  asbuilt::Result<std::vector<StationStats>> stats = asbuilt::Status::Internal("not run");
  arena.execute([&] { stats = Simulate(*scene, *stations, SimulationOptions{}, **sink, nullptr); });
  if (!stats.ok()) return Fail(stats.status());
  const double full_seconds = Seconds(full_start);
  std::printf(
      "{\"bench\":\"simulator_points\",\"scene\":\"%s\",\"threads\":%u,\"points\":%.0f,"
      "\"bytes\":%llu,\"seconds\":%.3f,\"points_per_s\":%.0f,\"edge_fraction\":%.4f}\n",
      name.c_str(), threads, cells, static_cast<unsigned long long>((*sink)->bytes_written()),
      full_seconds, cells / full_seconds,
      static_cast<double>((*stats)[0].counters.edge_cells) / cells);
  std::fflush(stdout);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  double points = 100e6, rays = 2e6;
  unsigned threads = 2;
  bool stream = true;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--points" && has_value) {
      points = std::atof(argv[++i]);
    } else if (arg == "--rays" && has_value) {
      rays = std::atof(argv[++i]);
    } else if (arg == "--threads" && has_value) {
      threads = static_cast<unsigned>(std::atoi(argv[++i]));
    } else if (arg == "--skip-stream") {
      stream = false;
    } else {
      std::fprintf(stderr,
                   "usage: asbuilt_bench_simulator [--points N] [--rays N] [--threads T] "
                   "[--skip-stream]\n");
      return 1;
    }
  }
  if (!(points >= 1 && rays >= 1 && threads >= 1)) {
    std::fprintf(stderr, "asbuilt_bench_simulator: --points, --rays and --threads must be >= 1\n");
    return 1;
  }
  if (stream && !StreamBench(points, threads)) return 1;
  for (const std::string& name : BuiltinSceneNames())
    if (!SceneBench(name, rays, threads)) return 1;
  return 0;
}
