// asbuilt_bench_las_station --las FILE --origin x,y,z [--threads N] [--memory BYTES] [--repeat R]
// [--dir DIR]: ingest of a single-station LAS with every point kept (issue 18), against reading
// the same file to /dev/null and against decoding it alone, in the same run.
//
// The file is a real or simulated single-station scan in world coordinates (bench/README.md
// makes one of 20 M points with the simulator and `export-points --frame world`), `--origin`
// its scanner's true position. Phases, each in a forked child so its peak RSS and CPU time are
// its own, the file read once beforehand so every phase sees it in the page cache, the rounds
// alternating and each phase keeping its best of R (default 3):
//   read:    the file to /dev/null in 1 MiB blocks (the baseline);
//   decode:  one pass of the LAS reader alone (ReadChunk + ParseChunk on the pass's threads, no
//            sink);
//   origin:  asbuilt ingest with --origin at the station (the grid follows the scanner);
//   centre:  asbuilt ingest without it (binned around the bounding-box centre).
// After each ingest: stored points, the stacked fraction (points behind a cell's lattice point),
// the grid, and the points layer's bytes per point (xyz + intensity; colour when the file has
// it). Prints one JSON line per phase and one with the ratios.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench/child_phase.hpp"
#include "engine/archive/archive_summary.hpp"
#include "engine/ingest/formats/las_format.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/ingest/pipeline/reader_pass.hpp"
#include "storage/byte_size.hpp"

namespace {

using namespace asbuilt;
using bench::Phase;

struct Config {
  std::string las, dir;
  std::optional<std::array<double, 3>> origin;
  unsigned threads = 2;
  std::uint64_t memory = 1ull << 30;
  int repeat = 3;
};

long long Decode(const Config& config) {
  auto opened = OpenLasReader(config.las, config.las);
  if (!opened.ok()) return -1;
  PassOptions pass = PassOptions::ForBudget(config.threads, config.memory, nullptr);
  long long points = 0;
  const Status status = ForEachBatch(**opened, pass, nullptr, [&](PointBatch& b) {
    for (std::size_t i = 0; i < b.size(); ++i)
      points += b.valid[i];
    return Status::Ok();
  });
  return status.ok() ? points : -1;
}

long long IngestLas(const Config& config, const std::string& archive, bool with_origin) {
  std::filesystem::remove_all(archive);
  IngestOptions options;
  options.archive = archive;
  options.files = {config.las};
  options.threads = config.threads;
  options.memory_bytes = config.memory;
  options.tile_size = 64;
  options.progress = ProgressMode::kNone;
  if (with_origin) options.origin = config.origin;
  auto report = Ingest(options, nullptr);
  if (!report.ok()) {
    std::fprintf(stderr, "ingest: %s\n", report.status().ToString().c_str());
    return -1;
  }
  return static_cast<long long>(report->files.at(0).points);
}

void PrintPhase(const char* phase, const Phase& p, double points, double bytes, double memory) {
  std::printf(
      "{\"phase\": \"%s\", \"seconds\": %.3f, \"cpu_seconds\": %.3f, \"points\": %.0f, "
      "\"mpoints_per_s\": %.2f, \"mb_per_s\": %.1f, \"peak_rss_mib\": %.1f, "
      "\"rss_over_memory\": %.3f, \"ok\": %s}\n",
      phase, p.seconds, p.cpu_seconds, points, points / p.seconds / 1e6, bytes / p.seconds / 1e6,
      p.peak_rss_kib / 1024.0, p.peak_rss_kib * 1024.0 / memory, p.items >= 0 ? "true" : "false");
  std::fflush(stdout);
}

// The archive's scan: stored points, stacked fraction, grid, bytes per point.
void PrintArchive(const char* phase, const std::string& archive) {
  auto store = OpenArchive(archive, {.read_only = true});
  if (!store.ok()) return;
  auto summary = SummarizeArchive(**store);
  if (!summary.ok() || summary->scans.empty()) return;
  const ScanInfo& scan = summary->scans[0];
  std::printf(
      "{\"phase\": \"%s\", \"records\": %llu, \"stored\": %llu, \"stacked\": %llu, "
      "\"stacked_fraction\": %.4f, \"columns\": %u, \"rows\": %u, \"bytes_per_point\": %.3f}\n",
      phase, static_cast<unsigned long long>(scan.stats.records),
      static_cast<unsigned long long>(scan.stats.points),
      static_cast<unsigned long long>(scan.stats.stacked),
      static_cast<double>(scan.stats.stacked) / static_cast<double>(scan.stats.points),
      scan.columns, scan.rows, summary->bytes_per_point());
  std::fflush(stdout);
}

Phase Best(const Phase& a, const Phase& b) {
  if (a.items < 0) return b;
  return b.items >= 0 && b.seconds < a.seconds ? b : a;
}

bool ParseArgs(int argc, char** argv, Config& config) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (arg == "--las") {
      config.las = next();
    } else if (arg == "--origin") {
      std::array<double, 3> o{};
      if (std::sscanf(next().c_str(), "%lf,%lf,%lf", &o[0], &o[1], &o[2]) != 3) return false;
      config.origin = o;
    } else if (arg == "--threads") {
      config.threads = static_cast<unsigned>(std::stoul(next()));
    } else if (arg == "--memory") {
      auto bytes = ParseByteSize(next());
      if (!bytes.ok()) return false;
      config.memory = *bytes;
    } else if (arg == "--repeat") {
      config.repeat = std::max(1, std::stoi(next()));
    } else if (arg == "--dir") {
      config.dir = next();
    } else {
      return false;
    }
  }
  return !config.las.empty() && config.origin.has_value();
}

}  // namespace

int main(int argc, char** argv) {
  Config config;
  if (!ParseArgs(argc, argv, config)) {
    std::fprintf(stderr,
                 "usage: %s --las FILE --origin x,y,z [--threads N] [--memory BYTES] "
                 "[--repeat R] [--dir DIR]\n",
                 argv[0]);
    return 1;
  }
  if (config.dir.empty()) config.dir = "/tmp/asbuilt-bench-las-" + std::to_string(getpid());
  std::filesystem::create_directories(config.dir);
  const std::string with = config.dir + "/origin", without = config.dir + "/centre";
  const double bytes = static_cast<double>(std::filesystem::file_size(config.las));
  (void)bench::ReadToDevNull(config.las);  // into the page cache
  Phase read, decode, origin, centre;
  for (int round = 0; round < config.repeat; ++round) {
    read = Best(read, bench::RunChild([&] { return bench::ReadToDevNull(config.las); }));
    decode = Best(decode, bench::RunChild([&] { return Decode(config); }));
    origin = Best(origin, bench::RunChild([&] { return IngestLas(config, with, true); }));
    centre = Best(centre, bench::RunChild([&] { return IngestLas(config, without, false); }));
  }
  const double points = static_cast<double>(decode.items);
  const double memory = static_cast<double>(config.memory);
  PrintPhase("read", read, points, bytes, memory);
  PrintPhase("decode", decode, points, bytes, memory);
  PrintPhase("ingest_origin", origin, static_cast<double>(origin.items), bytes, memory);
  PrintArchive("ingest_origin", with);
  PrintPhase("ingest_centre", centre, static_cast<double>(centre.items), bytes, memory);
  PrintArchive("ingest_centre", without);
  std::printf(
      "{\"file_mb\": %.1f, \"threads\": %u, \"memory_mib\": %.0f, \"repeat\": %d, "
      "\"origin_over_read\": %.2f, \"origin_over_decode\": %.2f, \"centre_over_read\": %.2f, "
      "\"decode_over_read\": %.2f}\n",
      bytes / 1e6, config.threads, memory / (1 << 20), config.repeat, origin.seconds / read.seconds,
      origin.seconds / decode.seconds, centre.seconds / read.seconds,
      decode.seconds / read.seconds);
  std::filesystem::remove_all(config.dir);
  return 0;
}
