// `asbuilt bench io`: what this machine's storage and the engine on it sustain, measured on a
// scratch directory that is removed afterwards (tools/io_bench/io_bench.hpp); a table or --json.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "engine/run/progress.hpp"
#include "storage/byte_size.hpp"
#include "tools/cli/commands.hpp"
#include "tools/io_bench/io_bench.hpp"

namespace asbuilt::cli {
namespace {

std::atomic<bool> g_bench_interrupted{false};

extern "C" void OnBenchInterrupt(int) {
  g_bench_interrupted.store(true);
}

struct BenchIoOptions {
  std::string dir;
  std::string size = "1G";
  std::uint32_t tile = 64;
  bool cold = false;
  bool json = false;
};

// The table's rows: measure, label (what a reader needs to know to read the figure).
struct Line {
  const char* measure;
  const char* label;
};
constexpr Line kLines[] = {
    {"plain_sequential_write_fsync", "plain files: sequential write + fsync"},
    {"plain_sequential_read_warm", "plain files: sequential read, warm"},
    {"plain_sequential_read_cold", "plain files: sequential read, cold"},
    {"tile_sequential_read_warm", "tiles: key-order read + decode, warm"},
    {"tile_sequential_read_cold", "tiles: key-order read + decode, cold"},
    {"tile_random_read_warm", "tiles: random read + decode, warm"},
    {"tile_random_read_warm_p50", "  latency p50"},
    {"tile_random_read_warm_p99", "  latency p99"},
    {"tile_random_read_cold", "tiles: random read + decode, cold"},
    {"tile_random_read_cold_p50", "  latency p50"},
    {"tile_random_read_cold_p99", "  latency p99"},
    {"tile_decode", "tile decode (in memory, raw bytes)"},
    {"tile_decode_points", "tile decode"},
    {"zstd_decode", "baseline: Zstd decode of the same frames"},
    {"lmdb_commit", "LMDB synced commits of one tile"},
    {"lmdb_commit_p50", "  latency p50"},
    {"lmdb_commit_p99", "  latency p99"},
};

nlohmann::json ToJson(const IoBenchReport& report, const IoBenchOptions& options) {
  nlohmann::json rows = nlohmann::json::array();
  for (const IoBenchRow& row : report.rows)
    rows.push_back({{"measure", row.measure},
                    {"unit", row.unit},
                    {"threads", row.threads},
                    {"value", row.value}});
  return {{"bench", "io"},
          {"scratch_directory", report.scratch_directory},
          {"parent_directory", options.parent_directory},
          {"file_system", report.file_system},
          {"size_bytes", options.size_bytes},
          {"plain_bytes", report.plain_bytes},
          {"archive_bytes", report.archive_bytes},
          {"tile_size", report.tile_size},
          {"tiles", report.tiles},
          {"points", report.points},
          {"threads", report.thread_counts},
          {"cold", options.cold},
          {"archive_cold_method", report.archive_cold_method},
          {"plain_cold_method", report.plain_cold_method},
          {"resident_after_drop", report.resident_after_drop},
          {"cold_effective", report.cold_effective},
          {"rows", rows}};
}

void PrintTable(const IoBenchReport& report, const IoBenchOptions& options) {
  std::printf(
      "asbuilt bench io: %s on %s, %s of scratch data (%llu tiles of %u x %u, %llu points)\n",
      options.parent_directory.c_str(), report.file_system.c_str(),
      FormatByteSize(options.size_bytes).c_str(), static_cast<unsigned long long>(report.tiles),
      report.tile_size, report.tile_size, static_cast<unsigned long long>(report.points));
  if (options.cold)
    std::printf(
        "cold cache: archive by posix_fadvise(DONTNEED), %.1f %% of its pages still resident "
        "after the drop (%s); plain files by %s\n",
        100.0 * report.resident_after_drop,
        report.cold_effective ? "effective: cold reads slower than warm"
                              : "NOT effective: cold figures are warm ones",
        report.plain_cold_method == "o_direct" ? "O_DIRECT" : "posix_fadvise(DONTNEED)");
  std::printf("%-42s %-10s", "measure", "unit");
  for (unsigned threads : report.thread_counts)
    std::printf(" %10u thr", threads);
  std::printf("\n");
  for (const Line& line : kLines) {
    const IoBenchRow* first = nullptr;
    for (const IoBenchRow& row : report.rows)
      if (row.measure == line.measure) first = first ? first : &row;
    if (first == nullptr) continue;
    std::printf("%-42s %-10s", line.label, first->unit.c_str());
    for (unsigned threads : report.thread_counts)
      std::printf(" %14.1f", report.Value(line.measure, threads));
    std::printf("\n");
  }
}

}  // namespace

void AddBenchCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<BenchIoOptions>();
  // Set by the chosen benchmark's parse callback, run by the command's action.
  auto chosen = std::make_shared<std::function<Status()>>();
  CLI::App* bench = AddCommand(
      app, invocation, "bench", "Benchmarks of this machine and the engine on it: io",
      [chosen]() -> Status {
        if (!*chosen)
          return Status::InvalidArgument("bench needs a benchmark (run 'asbuilt bench --help')");
        return (*chosen)();
      });
  bench->require_subcommand(1);
  CLI::App* io = bench->add_subcommand(
      "io",
      "Storage and engine I/O on a scratch directory (removed afterwards): sequential write with "
      "fsync, sequential and random tile reads warm (and cold with --cold), tile decode against "
      "Zstd, LMDB commit latency, at 1 and --threads threads. The default --size 1G takes "
      "about a minute on a 2-core machine");
  io->fallthrough();
  io->add_option("--dir", options->dir,
                 "Where to create the scratch directory (default: the system temp dir)");
  io->add_option("--size", options->size,
                 "Bound on the scratch data, half plain files, half tile archive (default 1G, "
                 "about a minute on a 2-core machine)");
  io->add_option("--tile", options->tile, "Tile size of the synthetic archive (default 64)")
      ->check(CLI::Range(8u, 1024u));
  io->add_flag("--cold", options->cold,
               "Also read with a dropped page cache (posix_fadvise DONTNEED; O_DIRECT for plain "
               "files where allowed) and say whether the drop worked");
  io->add_flag("--json", options->json, "Print the results as one JSON object instead of a table");
  io->parse_complete_callback([chosen, options, &invocation] {
    *chosen = [options, &invocation]() -> Status {
      IoBenchOptions bench_options;
      std::error_code ignored;
      bench_options.parent_directory = options->dir.empty()
                                           ? std::filesystem::temp_directory_path(ignored).string()
                                           : options->dir;
      ASBUILT_ASSIGN_OR_RETURN(bench_options.size_bytes, ParseByteSize(options->size));
      bench_options.tile_size = options->tile;
      bench_options.cold = options->cold;
      bench_options.threads = invocation.common.EffectiveThreads();
      bench_options.memory_bytes = invocation.common.memory_bytes;
      bench_options.cancel = &g_bench_interrupted;
      ProgressReporter progress("bench io", 0, "phases", invocation.common.progress);
      bench_options.progress = &progress;
      // SIGINT/SIGTERM stop the run; the scratch directory is removed on the way out.
      struct sigaction action {};
      action.sa_handler = OnBenchInterrupt;
      struct sigaction previous_int {
      }, previous_term{};
      sigaction(SIGINT, &action, &previous_int);
      sigaction(SIGTERM, &action, &previous_term);
      auto report = RunIoBench(bench_options);
      sigaction(SIGINT, &previous_int, nullptr);
      sigaction(SIGTERM, &previous_term, nullptr);
      progress.Finish();
      if (!report.ok()) return report.status();
      if (options->json)
        std::printf("%s\n", ToJson(*report, bench_options).dump().c_str());
      else if (!invocation.common.quiet)
        PrintTable(*report, bench_options);
      return Status::Ok();
    };
  });
}

}  // namespace asbuilt::cli
