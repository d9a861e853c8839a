// `asbuilt ingest ARCHIVE FILE...`: scan files into an archive (created when missing).
#include <CLI/CLI.hpp>
#include <array>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>

#include "engine/ingest/ingest.hpp"
#include "storage/archive_meta.hpp"
#include "storage/blob_codec.hpp"
#include "tools/cli/cluster_command.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/overview_write.hpp"
#include "tools/cli/summary_print.hpp"
#include "tools/cluster/cluster_ingest.hpp"
#include "tools/cluster/cluster_spec.hpp"

namespace asbuilt::cli {
namespace {

std::atomic<bool> g_interrupted{false};

extern "C" void OnInterrupt(int) {
  g_interrupted.store(true);
}

struct IngestCliOptions {
  std::string archive;
  std::vector<std::string> files;
  std::uint32_t tile = 64;
  double quantum = 1e-4;
  int zstd_level = kTileZstdLevel;
  bool replace = false;
  std::string origin;     // "x,y,z" for unstructured formats
  double resolution = 0;  // degrees; 0 = fitted to the points
  std::string cluster;    // --cluster SPEC (tools/cluster/cluster_spec.hpp); "" = this process
  bool overview = true;   // store each scan's reflectance overview (--no-overview: not)
};

// "x,y,z" → three finite numbers.
Result<std::array<double, 3>> ParseOrigin(const std::string& text) {
  std::array<double, 3> origin{};
  std::size_t pos = 0;
  for (int i = 0; i < 3; ++i) {
    const std::size_t end = i < 2 ? text.find(',', pos) : text.size();
    if (end == std::string::npos) break;
    const std::string part = text.substr(pos, end - pos);
    char* stop = nullptr;
    origin[static_cast<std::size_t>(i)] = std::strtod(part.c_str(), &stop);
    if (part.empty() || *stop != '\0' || !std::isfinite(origin[static_cast<std::size_t>(i)]))
      return Status::InvalidArgument("--origin '" + text + "' is not x,y,z");
    pos = end + 1;
    if (i == 2) return origin;
  }
  return Status::InvalidArgument("--origin '" + text + "' is not x,y,z");
}

// What --replace did to each scan it replaced: kept its id and name, or deleted; and the
// derived layers deleted with it.
void PrintReplaced(const IngestedFile& file, std::FILE* out) {
  for (const ReplacedScanReport& scan : file.replaced) {
    std::string layers;
    for (const std::string& layer : scan.layers)
      layers += (layers.empty() ? "" : ", ") + layer;
    const std::string what = scan.kept ? "replaced under the same id and name"
                                       : "deleted (the file now holds fewer scans)";
    const std::string derived =
        layers.empty() ? "it had no derived layers" : "derived layers deleted: " + layers;
    std::fprintf(out, "scan %u %s: %s; %s\n", scan.id, scan.name.c_str(), what.c_str(),
                 derived.c_str());
  }
}

// What an ingest did, file by file, as the command prints it (also each cluster worker's part).
void PrintReport(const IngestReport& report, std::FILE* out) {
  for (const IngestedFile& file : report.files) {
    if (file.skipped) {
      std::fprintf(out, "%s: already ingested (use --replace to ingest it again)\n",
                   file.path.c_str());
      continue;
    }
    PrintReplaced(file, out);
    for (const ScanInfo& scan : file.scans) {
      std::fprintf(out, "scan %u %s: %u x %u cells, %llu points (%llu stacked), %llu no-return\n",
                   scan.id, scan.name.c_str(), scan.columns, scan.rows,
                   static_cast<unsigned long long>(scan.stats.points),
                   static_cast<unsigned long long>(scan.stats.stacked),
                   static_cast<unsigned long long>(scan.stats.no_return));
      PrintRecords(scan.stats, out);
      PrintAttributes(scan.attributes, out);
    }
    std::fprintf(out, "%s: %s%zu scan(s), %llu points in %.2f s (%.2f M points/s)\n",
                 file.path.c_str(), file.resumed ? "resumed, " : "", file.scans.size(),
                 static_cast<unsigned long long>(file.points), file.seconds,
                 file.seconds > 0 ? static_cast<double>(file.points) / file.seconds / 1e6 : 0.0);
    for (const std::string& note : file.notes)
      std::fprintf(out, "%s: %s\n", file.path.c_str(), note.c_str());
    if (file.clamped_intensity)
      std::fprintf(out, "%s: %llu intensities outside 0..1 were clamped\n", file.path.c_str(),
                   static_cast<unsigned long long>(file.clamped_intensity));
  }
}

// `--cluster SPEC`: local:N starts the same command as N MPI ranks (each reporting for itself
// through rank 0), mpi runs this process's share of a job mpirun started.
Status RunCluster(const std::string& spec_text, IngestOptions ingest, bool overview,
                  Invocation& invocation) {
  ASBUILT_ASSIGN_OR_RETURN(const cluster::ClusterSpec spec, cluster::ParseClusterSpec(spec_text));
  if (ingest.replace)
    return Status::InvalidArgument(
        "--replace does not apply with --cluster: replace files with "
        "a single-process ingest after `asbuilt merge`");
  if (spec.kind == cluster::ClusterSpec::Kind::kLocal)
    return LaunchLocalCluster(spec.workers, invocation);
  ingest.progress = ProgressMode::kNone;  // several ranks share one terminal
  const cluster::MpiSession session;
  const bool quiet = invocation.common.quiet;
  return cluster::RunMpiIngest(
      session, ingest, &g_interrupted,
      [quiet](const IngestReport& report) -> std::string {
        if (quiet) return {};
        char* text = nullptr;
        std::size_t size = 0;
        std::FILE* out = open_memstream(&text, &size);
        if (!out) return {};
        PrintReport(report, out);
        std::fclose(out);
        std::string result(text, size);
        std::free(text);
        return result;
      },
      quiet,
      // Each worker stores its scans' reflectance overviews in its shard (the studio's first
      // screen of an unmerged archive; `merge` copies them), quietly: the ranks share stderr.
      [overview, &ingest](const std::string& shard) -> Status {
        if (!overview) return Status::Ok();
        std::vector<std::uint32_t> scans;
        {
          ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(shard, {.read_only = true}));
          ASBUILT_ASSIGN_OR_RETURN(const auto all, ReadScans(*store));
          for (const ScanInfo& scan : all)
            scans.push_back(scan.id);
        }
        return WriteScanOverviews(shard, scans, {ImageKind::kReflectance}, ingest.threads,
                                  ingest.memory_bytes, /*quiet=*/true, /*missing_only=*/true);
      });
}

}  // namespace

void AddIngestCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<IngestCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "ingest",
      "Ingest scan files (PTX, PLY, PCD, XYZ/TXT/CSV, E57, LAS) into an archive; resumes an "
      "interrupted ingest of the same file, skips a finished one and refuses one changed since "
      "(see --replace); each ingest of standard input (-) adds new scans and cannot resume",
      [options, &invocation]() -> Status {
        IngestOptions ingest;
        ingest.archive = options->archive;
        ingest.files = options->files;
        ingest.tile_size = options->tile;
        ingest.quantum = options->quantum;
        ingest.quantum_given = invocation.common.quantum_given;
        ingest.replace = options->replace;
        ingest.threads = invocation.common.EffectiveThreads();
        ingest.memory_bytes = invocation.common.memory_bytes;
        ingest.progress = invocation.common.progress;
        ingest.zstd_level = options->zstd_level;
        if (!options->origin.empty()) {
          auto origin = ParseOrigin(options->origin);
          if (!origin.ok()) return origin.status();
          ingest.origin = *origin;
        }
        ingest.resolution_degrees = options->resolution;
        // SIGINT stops the read stage; finished bands are committed and a rerun resumes.
        struct sigaction action {};
        action.sa_handler = OnInterrupt;
        struct sigaction previous {};
        sigaction(SIGINT, &action, &previous);
        if (!options->cluster.empty()) {
          const Status status = RunCluster(options->cluster, ingest, options->overview, invocation);
          sigaction(SIGINT, &previous, nullptr);
          return status;
        }
        auto report = Ingest(ingest, &g_interrupted);
        sigaction(SIGINT, &previous, nullptr);
        if (!report.ok()) return report.status();
        if (!invocation.common.quiet) PrintReport(*report, stdout);
        if (!options->overview) return Status::Ok();
        // The first screen of the studio from a few reads (stored_overview.hpp): every scan
        // without a current one — those just written, and those of a run killed before this.
        std::vector<std::uint32_t> scans;
        {
          ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(options->archive, {.read_only = true}));
          ASBUILT_ASSIGN_OR_RETURN(const auto all, ReadScans(*store));
          for (const ScanInfo& scan : all)
            scans.push_back(scan.id);
        }
        return WriteScanOverviews(options->archive, scans, {ImageKind::kReflectance},
                                  ingest.threads, ingest.memory_bytes, invocation.common.quiet,
                                  /*missing_only=*/true);
      });
  command->add_option("archive", options->archive, "Archive directory (created when missing)")
      ->required();
  command->add_option("files", options->files, "Scan files; - reads standard input")->required();
  command->add_option("--tile", options->tile, "Tile size T (T x T cells per tile)")
      ->capture_default_str()
      ->check(CLI::Range(4u, 4096u));
  command
      ->add_option_function<double>(
          "--quantum",
          [options, &invocation](double q) {
            options->quantum = q;
            invocation.common.quantum_given = true;
          },
          "Coordinate step in metres for a new archive (default 0.0001)")
      ->check(CLI::Range(1e-9, 1.0));
  command->add_option("--zstd-level", options->zstd_level, "Zstd level of stored tiles")
      ->capture_default_str()
      ->check(CLI::Range(1, 19));
  command->add_flag("--replace", options->replace,
                    "Ingest again files ingested before (changed or not): each scan keeps its id "
                    "and name, its derived layers (normals, smoothed, mesh, labels, ...) are "
                    "deleted and listed, scans the file no longer holds are deleted; an "
                    "interrupted --replace finishes when rerun");
  command->add_option("--origin", options->origin,
                      "Scanner origin x,y,z that unstructured points (PLY, PCD, XYZ, LAS, E57 "
                      "without rowIndex/columnIndex) are binned around (default: the file's "
                      "viewpoint or scan pose; LAS: its bounding-box centre; else 0,0,0)");
  command->add_flag("!--no-overview", options->overview,
                    "Do not store the scans' reflectance overview (the coarse zooms the browser "
                    "studio shows first; `asbuilt tiles --overview` stores it later)");
  command->add_option("--cluster", options->cluster,
                      "Ingest across workers (tools/cluster/README.md): local:N starts N MPI "
                      "workers on this machine; mpi is one rank of a job started with mpirun "
                      "(`mpirun -n N asbuilt ingest ... --cluster mpi`). Each worker writes a "
                      "shard of the archive; `asbuilt merge` folds them into one store");
  command
      ->add_option("--resolution", options->resolution,
                   "Angular cell size in degrees for unstructured points (default: fitted so the "
                   "occupied extent holds about one cell per point)")
      ->check(CLI::Range(1e-6, 90.0));
}

}  // namespace asbuilt::cli
