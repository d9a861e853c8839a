// asbuilt_bench_ingest --ptx FILE [--threads N] [--memory BYTES] [--dir DIR] [--keep]:
// points/s of PTX text and binary PLY ingest against two baselines measured in the same run:
// reading the same file to /dev/null, and PCL's loaders on the same points.
//
// The PTX file (a simulated scan; tools/bench passes build/bench-data/p8m.ptx) is ingested, and
// its stored points are exported (ExportPoints, scanner frame) as binary PLY (double x y z, float
// intensity: 28 bytes a point) and binary PCD (the same fields), into DIR (default a fresh
// directory under /tmp; --keep leaves it). Phases, each in a forked child so its peak RSS and CPU
// time are its own, the files read once beforehand so every phase sees them in the page cache:
//   ptx read, ptx ingest       the PTX to /dev/null; asbuilt ingest of it (structured lattice);
//   ply read, ply ingest       the PLY to /dev/null; asbuilt ingest of it (binned into an
//                              angular grid: two passes over the file, as for any cloud);
//   pcd read                   the PCD to /dev/null;
//   pcl ply load, pcl pcd load pcl::io::loadPLYFile / loadPCDFile into a PCLPointCloud2 (when
//                              PCL was found at build time; tools/setup --bench installs it).
// Ingests go into fresh archives with --memory (default 1 GiB), tile 64, the given threads.
// Points/s count the points the PTX ingest stored (the scan's returned points, which are also the
// PLY's and PCD's vertices), the same count for every phase. Prints one
// JSON line per phase (seconds, CPU seconds, points/s, MB/s, peak RSS) and one per format with
// the ratios, plus the load average at the start: the machine may be shared.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "bench/child_phase.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/points/point_export.hpp"

#ifdef ASBUILT_HAVE_PCL
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/pcl_config.h>
#include <pcl/point_types.h>
#endif

namespace {

using namespace asbuilt;
using bench::Phase;
using bench::ReadToDevNull;
using bench::RunChild;

long long IngestFile(const std::string& archive, const std::string& file, unsigned threads,
                     std::uint64_t memory) {
  std::filesystem::remove_all(archive);
  IngestOptions options;
  options.archive = archive;
  options.files = {file};
  options.threads = threads;
  options.memory_bytes = memory;
  options.tile_size = 64;
  options.progress = ProgressMode::kNone;
  auto report = Ingest(options, nullptr);
  if (!report.ok()) {
    std::fprintf(stderr, "ingest %s: %s\n", file.c_str(), report.status().ToString().c_str());
    return -1;
  }
  long long points = 0;
  for (const auto& f : report->files)
    points += static_cast<long long>(f.points);
  return points;
}

bool Export(const std::string& archive, const std::string& path, PointFileFormat format) {
  auto store = OpenArchive(archive, {.read_only = true});
  if (!store.ok()) return false;
  auto snapshot = (*store)->Snapshot();
  if (!snapshot.ok()) return false;
  auto scans = ReadScans(*snapshot);
  if (!scans.ok() || scans->empty()) return false;
  auto written =
      ExportPoints(**store, scans->front(), {format, CoordinateFrame::kScanner, path}, nullptr);
  if (!written.ok()) std::fprintf(stderr, "export: %s\n", written.status().ToString().c_str());
  return written.ok();
}

#ifdef ASBUILT_HAVE_PCL
// Into a PCLPointCloud2 (PCL's loader itself: the fields as stored, doubles included; a typed
// PointXYZI cloud would refuse the double coordinates).
long long PclLoad(const std::string& path, bool ply) {
  pcl::PCLPointCloud2 cloud;
  const int status = ply ? pcl::io::loadPLYFile(path, cloud) : pcl::io::loadPCDFile(path, cloud);
  return status < 0 ? -1 : static_cast<long long>(cloud.width) * cloud.height;
}
#endif

void Print(const char* format, const char* phase, const Phase& p, double points, double bytes) {
  std::printf(
      "{\"bench\": \"ingest\", \"format\": \"%s\", \"phase\": \"%s\", \"seconds\": %.3f, "
      "\"cpu_seconds\": %.3f, \"points\": %.0f, \"mpoints_per_s\": %.2f, \"mb_per_s\": %.1f, "
      "\"peak_rss_mib\": %.1f, \"ok\": %s}\n",
      format, phase, p.seconds, p.cpu_seconds, points, points / p.seconds / 1e6,
      bytes / p.seconds / 1e6, p.peak_rss_kib / 1024.0, p.items >= 0 ? "true" : "false");
  std::fflush(stdout);
}

double FileBytes(const std::string& path) {
  return static_cast<double>(std::filesystem::file_size(path));
}

}  // namespace

int main(int argc, char** argv) {
  std::string ptx, dir;
  unsigned threads = 2;
  std::uint64_t memory = 1ull << 30;
  bool keep = false, usage = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (arg == "--ptx")
      ptx = next();
    else if (arg == "--threads")
      threads = static_cast<unsigned>(std::stoul(next()));
    else if (arg == "--memory")
      memory = std::stoull(next());
    else if (arg == "--dir")
      dir = next();
    else if (arg == "--keep")
      keep = true;
    else
      usage = true;
  }
  if (usage || ptx.empty() || !std::filesystem::exists(ptx)) {
    std::fprintf(stderr,
                 "usage: %s --ptx FILE [--threads N] [--memory BYTES] [--dir DIR] [--keep]\n",
                 argv[0]);
    return 1;
  }
  if (dir.empty()) dir = "/tmp/asbuilt-bench-ingest-" + std::to_string(getpid());
  std::filesystem::create_directories(dir);
  double load[3] = {0, 0, 0};
  if (getloadavg(load, 3) < 0) load[0] = -1;
  const std::string ply = dir + "/points.ply", pcd = dir + "/points.pcd";
  const std::string archive = dir + "/archive";

  // PTX: its cells (the points/s of a lattice count every cell, returned or not).
  (void)ReadToDevNull(ptx);
  const Phase ptx_read = RunChild([&] { return ReadToDevNull(ptx); });
  const Phase ptx_ingest = RunChild([&] { return IngestFile(archive, ptx, threads, memory); });
  const double ptx_points = static_cast<double>(ptx_ingest.items);  // returned points
  if (ptx_ingest.items < 0 || !Export(archive, ply, PointFileFormat::kPly) ||
      !Export(archive, pcd, PointFileFormat::kPcd)) {
    std::fprintf(stderr, "bench: the PTX ingest or the export failed\n");
    return 1;
  }
  std::filesystem::remove_all(archive);
  const double ptx_bytes = FileBytes(ptx), ply_bytes = FileBytes(ply), pcd_bytes = FileBytes(pcd);
  Print("ptx", "read", ptx_read, ptx_points, ptx_bytes);
  Print("ptx", "ingest", ptx_ingest, ptx_points, ptx_bytes);

  // PLY and PCD hold the same points (the PTX scan's returned points).
  (void)ReadToDevNull(ply);
  (void)ReadToDevNull(pcd);
  const Phase ply_read = RunChild([&] { return ReadToDevNull(ply); });
  const Phase ply_ingest = RunChild([&] { return IngestFile(archive, ply, threads, memory); });
  std::filesystem::remove_all(archive);
  const Phase pcd_read = RunChild([&] { return ReadToDevNull(pcd); });
  Print("ply", "read", ply_read, ptx_points, ply_bytes);
  Print("ply", "ingest", ply_ingest, ptx_points, ply_bytes);
  Print("pcd", "read", pcd_read, ptx_points, pcd_bytes);
  double pcl_ply = 0, pcl_pcd = 0;
#ifdef ASBUILT_HAVE_PCL
  const Phase ply_pcl = RunChild([&] { return PclLoad(ply, true); });
  const Phase pcd_pcl = RunChild([&] { return PclLoad(pcd, false); });
  Print("ply", "pcl ply load", ply_pcl, ptx_points, ply_bytes);
  Print("pcd", "pcl pcd load", pcd_pcl, ptx_points, pcd_bytes);
  pcl_ply = ply_pcl.seconds;
  pcl_pcd = pcd_pcl.seconds;
  const char* pcl_version = PCL_VERSION_PRETTY;
#else
  const char* pcl_version = "not found at build time";
#endif
  auto ratio = [](double a, double b) { return b > 0 ? a / b : 0.0; };
  std::printf(
      "{\"bench\": \"ingest_ratios\", \"threads\": %u, \"memory_mib\": %.0f, \"load_average\": "
      "%.2f, \"points\": %.0f, \"pcl\": \"%s\", \"ptx_ingest_over_read\": %.2f, "
      "\"ptx_ingest_over_pcl_ply\": %.2f, \"ptx_ingest_over_pcl_pcd\": %.2f, "
      "\"ply_ingest_over_read\": %.2f, \"ply_ingest_over_pcl_ply\": %.2f, "
      "\"ply_ingest_over_pcl_pcd\": %.2f}\n",
      threads, static_cast<double>(memory) / (1 << 20), load[0], ptx_points, pcl_version,
      ratio(ptx_ingest.seconds, ptx_read.seconds), ratio(ptx_ingest.seconds, pcl_ply),
      ratio(ptx_ingest.seconds, pcl_pcd), ratio(ply_ingest.seconds, ply_read.seconds),
      ratio(ply_ingest.seconds, pcl_ply), ratio(ply_ingest.seconds, pcl_pcd));
  if (!keep) std::filesystem::remove_all(dir);
  return 0;
}
