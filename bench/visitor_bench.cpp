// asbuilt_bench_visitors ARCHIVE [--threads N] [--engine-only] [--repeat N]: throughput of the
// visitor engine and its visitors on a copy of ARCHIVE (the original is not touched). Prints JSON
// lines:
//   - raw: every point tile read and decoded in parallel (the floor a pass cannot beat);
//   - noop: a halo-0 visitor that writes an empty layer, through the whole scheduler, and its
//     rate as a fraction of raw (target >= 0.8); raw and noop alternate N times (default 3) and
//     each keeps its best;
//   - smooth with tukey, lorentz and ls, and normals: points/s;
//   - tukey_vs_lorentz: Tukey's speed over the Lorentzian's (seed 000 §4.1 reports 1.4).
// All figures come from the same run on the same machine. The PCL comparison of smoothing and
// normals, which needs the truth of a scene, is bench/smoothing_bench.cpp.
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "algorithms/normals.hpp"
#include "algorithms/smoothing.hpp"
#include "bench/fresh_run.hpp"
#include "engine/visit/scheduler.hpp"
#include "engine/visit/tile_context.hpp"
#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"

namespace {

using namespace asbuilt;

// Writes an empty layer of its own name (a layer per repetition: a rerun under one name would
// first delete the previous run's tiles, work the first run does not do).
class NoopVisitor final : public Visitor {
 public:
  explicit NoopVisitor(std::string layer) : layer_(std::move(layer)) {}
  std::string name() const override { return "noop"; }
  std::string parameters() const override { return ""; }
  std::string output() const override { return layer_; }
  int halo() const override { return 0; }
  Status Visit(TileContext&) const override { return Status::Ok(); }

 private:
  std::string layer_;
};

using bench::FreshRun;

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Reads and decodes every point tile of every scan with `threads` threads; returns points/s.
Result<double> RawReadDecode(TileStore& store, const std::vector<ScanInfo>& scans,
                             unsigned threads) {
  std::vector<TileKey> keys;
  {
    ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, store.Snapshot());
    ASBUILT_RETURN_IF_ERROR(snapshot.ForEach(Db::kTiles, {}, [&](auto key, auto) {
      ASBUILT_ASSIGN_OR_RETURN(const TileKey k, DecodeTileKey(key));
      if (k.layer == kPointsLayer) keys.push_back(k);
      return Status::Ok();
    }));
  }
  (void)scans;
  std::atomic<std::uint64_t> points{0};
  std::atomic<bool> failed{false};
  const auto start = std::chrono::steady_clock::now();
  tbb::task_arena arena(static_cast<int>(threads));
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, keys.size(), 4), [&](const auto& range) {
      auto snapshot = store.Snapshot();
      if (!snapshot.ok()) {
        failed = true;
        return;
      }
      for (std::size_t i = range.begin(); i != range.end(); ++i) {
        auto blob = snapshot->Get(Db::kTiles, EncodeTileKey(keys[i]));
        if (!blob.ok() || !*blob) {
          failed = true;
          return;
        }
        // Copied out like the scheduler's read stage, then decoded with its lookup table.
        const std::vector<std::uint8_t> bytes((*blob)->begin(), (*blob)->end());
        auto tile = DecodePointTile(bytes);
        if (!tile.ok()) {
          failed = true;
          return;
        }
        const DecodedPoints decoded(std::move(tile).value());
        points += decoded.tile().size();
      }
    });
  });
  if (failed) return Status::Corruption("a point tile did not read or decode");
  return static_cast<double>(points.load()) / Seconds(start);
}

// One pass of `visitor` over every scan; points/s.
Result<double> Pass(TileStore& store, const std::vector<ScanInfo>& scans, const Visitor& visitor,
                    unsigned threads) {
  SchedulerOptions options;
  options.threads = threads;
  std::uint64_t points = 0;
  static int run = 0;
  const FreshRun fresh(visitor, ++run);
  const auto start = std::chrono::steady_clock::now();
  for (const ScanInfo& scan : scans) {
    ASBUILT_ASSIGN_OR_RETURN(const VisitorPassStats stats,
                             RunVisitors(store, scan, {&fresh}, options));
    points += stats.points_visited;
  }
  return static_cast<double>(points) / Seconds(start);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(
        stderr,
        "usage: asbuilt_bench_visitors ARCHIVE [--threads N] [--engine-only] [--repeat N]\n");
    return 1;
  }
  unsigned threads = 2;
  bool engine_only = false;  // raw and no-op only: for archives too large to smooth quickly
  int repeat = 3;
  for (int i = 2; i < argc; ++i) {
    if (std::strcmp(argv[i], "--threads") == 0 && i + 1 < argc)
      threads = static_cast<unsigned>(std::stoul(argv[++i]));
    else if (std::strcmp(argv[i], "--engine-only") == 0)
      engine_only = true;
    else if (std::strcmp(argv[i], "--repeat") == 0 && i + 1 < argc)
      repeat = std::max(1, std::stoi(argv[++i]));
  }
  namespace fs = std::filesystem;
  const fs::path copy =
      fs::temp_directory_path() / ("asbuilt_bench_visitors_" + std::to_string(::getpid()));
  std::error_code error;
  fs::copy(argv[1], copy, fs::copy_options::recursive, error);
  if (error) {
    std::fprintf(stderr, "cannot copy %s: %s\n", argv[1], error.message().c_str());
    return 1;
  }
  int exit_code = 0;
  {
    auto store = OpenArchive(copy.string(), {});
    if (!store.ok()) {
      std::fprintf(stderr, "%s\n", store.status().ToString().c_str());
      fs::remove_all(copy);
      return 2;
    }
    std::vector<ScanInfo> scans;
    std::uint64_t total = 0;
    {
      auto snapshot = (*store)->Snapshot();
      auto read = ReadScans(*snapshot);
      if (read.ok()) scans = *read;
      for (const ScanInfo& scan : scans)
        total += scan.stats.points;
    }
    auto report = [&](const char* what, Result<double> rate, const char* extra = "") {
      if (!rate.ok()) {
        std::fprintf(stderr, "%s: %s\n", what, rate.status().ToString().c_str());
        exit_code = 3;
        return 0.0;
      }
      std::printf(
          "{\"bench\": \"%s\", \"threads\": %u, \"points\": %llu, \"points_per_s\": %.0f%s}\n",
          what, threads, static_cast<unsigned long long>(total), *rate, extra);
      std::fflush(stdout);
      return *rate;
    };
    // The engine's overhead is a ratio of two short runs on a shared machine: they alternate
    // `repeat` times and each keeps its best rate, so that a burst of load on the other core
    // does not decide the ratio.
    Result<double> best_raw = 0.0, best_pass = 0.0;
    for (int r = 0; r < repeat; ++r) {
      const auto raw_rate = RawReadDecode(**store, scans, threads);
      if (!raw_rate.ok() || *raw_rate > *best_raw) best_raw = raw_rate;
      if (!best_raw.ok()) break;
      const NoopVisitor noop("noop" + std::to_string(r));
      const auto pass_rate = Pass(**store, scans, noop, threads);
      if (!pass_rate.ok() || *pass_rate > *best_pass) best_pass = pass_rate;
      if (!best_pass.ok()) break;
    }
    char best_of[48];
    std::snprintf(best_of, sizeof best_of, ", \"best_of\": %d", repeat);
    const double raw = report("raw_read_decode", best_raw, best_of);
    const double pass = report("noop_pass", best_pass, best_of);
    std::printf("{\"bench\": \"noop_vs_raw\", \"ratio\": %.3f, \"target\": 0.8}\n",
                raw > 0 ? pass / raw : 0.0);
    if (engine_only) {
      store->reset();
      fs::remove_all(copy);
      return exit_code;
    }
    double rates[3] = {0, 0, 0};
    const RobustEstimator estimators[3] = {RobustEstimator::kTukey, RobustEstimator::kLorentzian,
                                           RobustEstimator::kLeastSquares};
    const char* names[3] = {"smooth_tukey", "smooth_lorentz", "smooth_ls"};
    for (int i = 0; i < 3; ++i) {
      SmoothingOptions options;
      options.estimator = estimators[i];
      rates[i] = report(names[i], Pass(**store, scans, SmoothVisitor(options), threads));
    }
    std::printf("{\"bench\": \"tukey_vs_lorentz\", \"speedup\": %.3f, \"paper\": 1.4}\n",
                rates[1] > 0 ? rates[0] / rates[1] : 0.0);
    report("normals", Pass(**store, scans, NormalsVisitor(5), threads));
  }
  fs::remove_all(copy);
  return exit_code;
}
