// `asbuilt distance ARCHIVE --scan ID --model S.step|S.off|... [--histogram FILE.json] [--bins N]
// [--range LO,HI] [--chordal M] [--json]`: the distance field K of seed 001 eq 4.11 of the scan's
// mesh vertices (world frame) to a model, written as the per-point value layer `distance`
// (algorithms/update/distance_layer.hpp) and summarised: min, max, mean, RMS, percentiles and a
// histogram. SIGINT commits the tiles done; a rerun with the same model resumes.
#include <oneapi/tbb/task_arena.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "algorithms/update/distance_layer.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_measures.hpp"
#include "engine/formats/output_file.hpp"
#include "engine/run/archive_lock.hpp"
#include "engine/run/progress.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"
#include "tools/cli/interrupt.hpp"

namespace asbuilt::cli {
namespace {

struct DistanceCliOptions {
  std::string archive, scan, model, histogram;
  std::uint32_t bins = 50;
  std::vector<double> range{-0.05, 0.05};
  double chordal = 0.0005;
  bool json = false;
};

nlohmann::json StatsJson(const DistanceStats& s) {
  nlohmann::json percentiles = nlohmann::json::object();
  for (const auto& [p, v] : s.percentiles) {
    char key[16];
    std::snprintf(key, sizeof key, "p%g", p);
    percentiles[key] = v;
  }
  return {{"count", s.count},       {"missing", s.missing},
          {"min", s.min},           {"max", s.max},
          {"mean", s.mean},         {"rms", s.rms},
          {"mean_abs", s.mean_abs}, {"percentiles", percentiles}};
}

nlohmann::json HistogramJson(const DistanceStats& s) {
  return {{"lo", s.bins.lo},       {"hi", s.bins.hi},  {"bins", s.bins.bins},
          {"counts", s.histogram}, {"below", s.below}, {"above", s.above}};
}

void PrintStats(const DistanceStats& s, bool is_signed) {
  std::printf("%llu vertices (%llu points without a mesh vertex), %s distances, mm:\n",
              static_cast<unsigned long long>(s.count), static_cast<unsigned long long>(s.missing),
              is_signed ? "signed" : "unsigned");
  std::printf("  min %.3f  max %.3f  mean %.3f  rms %.3f  mean |d| %.3f\n", s.min * 1e3,
              s.max * 1e3, s.mean * 1e3, s.rms * 1e3, s.mean_abs * 1e3);
  std::printf(" ");
  for (const auto& [p, v] : s.percentiles)
    std::printf(" p%g %.3f", p, v * 1e3);
  std::printf("\n  histogram %g..%g mm in %u bins: %llu below, %llu above\n", s.bins.lo * 1e3,
              s.bins.hi * 1e3, s.bins.bins, static_cast<unsigned long long>(s.below),
              static_cast<unsigned long long>(s.above));
}

Status RunDistance(const DistanceCliOptions& o, const CommonOptions& common) {
  if (o.range.size() != 2) return Status::InvalidArgument("--range takes LO,HI in metres");
  const HistogramBins bins{o.range[0], o.range[1], o.bins};
  ASBUILT_RETURN_IF_ERROR(DistanceAccumulator::Check(bins));
  std::unique_ptr<OutputFile> histogram;
  if (!o.histogram.empty()) {
    ASBUILT_ASSIGN_OR_RETURN(histogram, OutputFile::Open(o.histogram));
  }
  const auto start = std::chrono::steady_clock::now();
  ASBUILT_ASSIGN_OR_RETURN(const SolidMesh model_mesh, ReadSolidMesh(o.model, o.chordal));
  ASBUILT_ASSIGN_OR_RETURN(const std::unique_ptr<DistanceModel> model,
                           DistanceModel::Build(model_mesh.mesh));
  if (!model->is_signed() && !common.quiet)
    std::fprintf(stderr,
                 "%s: the model is not closed (%llu unpaired edges): distances are unsigned\n",
                 o.model.c_str(), static_cast<unsigned long long>(model->unpaired_edges()));
  ASBUILT_ASSIGN_OR_RETURN(ArchiveLock lock, ArchiveLock::Acquire(o.archive, "distance"));
  ASBUILT_RETURN_IF_ERROR(RequireMergedArchive(o.archive, "distance"));
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(o.archive, {}));
  ASBUILT_ASSIGN_OR_RETURN(const auto scans, ReadScans(*store));
  ASBUILT_ASSIGN_OR_RETURN(const ScanInfo scan, FindScan(scans, o.scan));

  DistanceLayerOptions options;
  options.model_parameters = DistanceModelIdentity(o.model, model_mesh, o.chordal);
  options.bins = bins;
  options.memory_bytes = common.memory_bytes;
  options.cache_bytes = common.memory_bytes / 4;
  ProgressReporter progress("distance", 0, "tiles", common.progress, stderr);
  options.progress = [&](std::uint64_t done, std::uint64_t total) {
    progress.SetTotal(total);
    progress.Advance(1);
    (void)done;
  };
  const InterruptFlag interrupt;
  options.cancel = interrupt.flag();
  oneapi::tbb::task_arena arena(static_cast<int>(common.EffectiveThreads()));
  Result<DistanceLayerReport> report = Status::Internal("not run");
  arena.execute([&] { report = WriteDistanceLayer(*store, scan, *model, options); });
  progress.Finish();
  if (!report.ok()) return report.status();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  const nlohmann::json document = {{"archive", o.archive},
                                   {"scan", scan.name},
                                   {"scan_id", scan.id},
                                   {"model",
                                    {{"path", o.model},
                                     {"format", model_mesh.format},
                                     {"triangles", model_mesh.mesh.triangles.size()},
                                     {"signed", model->is_signed()},
                                     {"volume", SignedVolume(model_mesh.mesh)},
                                     {"area", SurfaceArea(model_mesh.mesh)}}},
                                   {"layer", kDistanceLayer},
                                   {"tiles", report->tiles},
                                   {"tiles_resumed", report->tiles_resumed},
                                   {"started_over", report->started_over},
                                   {"points", report->points},
                                   {"seconds", seconds},
                                   {"statistics", StatsJson(report->stats)},
                                   {"histogram", HistogramJson(report->stats)}};
  if (histogram) {
    ASBUILT_RETURN_IF_ERROR(histogram->Write(document["histogram"].dump(1) + "\n"));
    ASBUILT_RETURN_IF_ERROR(histogram->Commit());
  }
  if (o.json) {
    std::printf("%s\n", document.dump(1).c_str());
  } else if (!common.quiet) {
    std::printf("scan %s: layer 'distance' over %llu tiles (%llu resumed) in %.2f s%s\n",
                scan.name.c_str(), static_cast<unsigned long long>(report->tiles),
                static_cast<unsigned long long>(report->tiles_resumed), seconds,
                report->started_over ? " (started over: another model or pose than before)" : "");
    PrintStats(report->stats, model->is_signed());
  }
  return Status::Ok();
}

}  // namespace

void AddDistanceCommand(CLI::App& app, Invocation& invocation) {
  auto o = std::make_shared<DistanceCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "distance",
      "Distance field K (seed 001 eq 4.11) of a scan's mesh vertices to a model (STEP or mesh "
      "file), as the value layer 'distance', with its statistics",
      [o, &invocation]() -> Status { return RunDistance(*o, invocation.common); });
  command->add_option("archive", o->archive, "Archive directory")->required();
  command->add_option("--scan", o->scan, "Scan id or name (needs 'asbuilt mesh')")->required();
  command
      ->add_option("--model", o->model,
                   "Model: .step/.stp, .obj, .off, .ply or .stl (world "
                   "frame, metres)")
      ->required();
  command->add_option("--histogram", o->histogram,
                      "Write the histogram as JSON to FILE (- : stdout)");
  command->add_option("--bins", o->bins, "Histogram bins (default 50)");
  command->add_option("--range", o->range, "Histogram range LO,HI, metres (default -0.05,0.05)")
      ->delimiter(',')
      ->expected(2);
  command->add_option("--chordal", o->chordal,
                      "Chordal tolerance of a STEP model's tessellation, metres (default 0.0005)");
  command->add_flag("--json", o->json, "Print the report as JSON");
}

}  // namespace asbuilt::cli
