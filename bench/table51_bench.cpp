// asbuilt_bench_table51 [--grid COLSxROWS] [--dir DIR] [--memory SIZE] [--threads N]
// [--repeat R] [--remesh EDGE]: seed 001's Table 5.1 on this machine (issue 22) — stages 1–7 of
// the solid update on a simulated sector of about 215 k triangles, and stage 8 on the resulting
// solid, against the seed's prototype (Hypostyle Hall, 215 492 triangles: 75.30 min for stages
// 1–7, 23.33 min for stage 8, on an 8-core i7; targets < 10 s each).
//   - data (once, kept in DIR/base): `asbuilt simulate --scene monument-damaged --grid` (default
//     2016 × 1008, which makes the sector below 215 k triangles), `ingest`, `mesh`: the archive a
//     user has before the update (the seed's pre-processing: the mesh from the point cloud);
//   - stages 1–8, each round in a fresh child process on a fresh copy of that archive (no
//     `distance` or `regions` layer to resume): RunSolidUpdate (what `asbuilt update-solid` runs)
//     over the monument above the ground (the sector box), seeds from every |K| > 5.5 mm, band
//     1 cm, regions that cannot be closed left out and counted; per-stage seconds, CPU seconds
//     and peak RSS of the child against `--memory` (default 1G); the G* written for stage 8;
//   - stage 8 alone in another fresh child: S and the G* read, H = S − G* / S ∪ G* (UpdateSolid,
//     its checks included), and H written as STEP (MeshToSolid of H + OCCT's writer), timed apart:
//     the seed's stage 8 ends with H in its CAD modeller, so the STEP file is reported beside it.
// Stage 3 (registration) is not run: the simulated scan is in its true pose (issue 21 registers).
// One JSON line per round and phase, then a summary line and the table on standard error.
#include <oneapi/tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "algorithms/update/mesh_input.hpp"
#include "algorithms/update/mesh_output.hpp"
#include "algorithms/update/solid_boolean.hpp"
#include "algorithms/update/solid_update_run.hpp"
#include "bench/child_phase.hpp"
#include "storage/byte_size.hpp"
#include "tests/support/run_command.hpp"

namespace {

using namespace asbuilt;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using nlohmann::json;

// Seed 001 Table 5.1, Hypostyle Hall (minutes).
constexpr double kSeedTriangles = 215492, kSeedStages17 = 75.30, kSeedStage8 = 23.33;
// The monument above the ground (the ground is not in the model: its K is its distance to it).
constexpr std::array<double, 6> kSectorBox{-15, -19.5, 0.03, 15, 15, 8.5};
constexpr double kThreshold = 0.0055, kBand = 0.01;

struct Options {
  std::string grid = "2016x1008", dir;
  std::uint64_t memory = 1ull << 30;
  unsigned threads = 0;
  int repeat = 3;
  double remesh = 0;
};

double Since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

bool Cli(const std::vector<std::string>& args, json& times, const std::string& name) {
  std::vector<std::string> argv{ASBUILT_CLI};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto start = Clock::now();
  const auto result = testing::RunCommand(argv);
  times[name] = Since(start);
  if (result.exit_code != 0)
    std::fprintf(stderr, "asbuilt %s failed (%d): %s\n", name.c_str(), result.exit_code,
                 result.err.c_str());
  return result.exit_code == 0;
}

// The archive with its mesh, and the model S, made once into DIR/base.
bool MakeData(const Options& o) {
  const fs::path base = fs::path(o.dir) / "base";
  if (fs::exists(base / "ready")) return true;
  fs::remove_all(base);
  fs::create_directories(base);
  const std::string ptx = (base / "m.ptx").string();
  json times;
  if (!Cli({"simulate", "--scene", "monument-damaged", "--stations", "1", "--grid", o.grid, "-o",
            ptx, "--truth", (base / "truth.json").string(), "--model-out",
            (base / "s.off").string(), "--quiet"},
           times, "simulate") ||
      !Cli({"ingest", (base / "archive").string(), ptx, "--quiet"}, times, "ingest") ||
      !Cli({"mesh", (base / "archive").string(), "--quiet"}, times, "mesh"))
    return false;
  fs::remove(ptx);
  std::ofstream(base / "ready") << "ok\n";
  std::printf("%s\n",
              json{{"bench", "table51_data"}, {"grid", o.grid}, {"seconds", times}}.dump().c_str());
  return true;
}

bool WriteJson(const fs::path& path, const json& doc) {
  std::ofstream out(path);
  out << doc.dump() << "\n";
  return static_cast<bool>(out);
}

// Stages 1–8 in this (child) process over DIR/run; the report in DIR/run/stages.json and the
// applied G* as DIR/run/g-K.off. The sector's triangles, or −1.
long long StagesOneToEight(const Options& o, const fs::path& run_dir) {
  auto store = OpenArchive((run_dir / "archive").string(), {});
  if (!store.ok()) return -1;
  auto scans = ReadScans(**store);
  if (!scans.ok() || scans->empty()) return -1;
  SolidUpdateRun run;
  run.model_path = (fs::path(o.dir) / "base" / "s.off").string();
  run.scans = {scans->front()};
  run.sector.box = kSectorBox;
  if (o.remesh > 0) run.remesh_edge = o.remesh;
  run.segment.seed_threshold = kThreshold;
  run.segment.threshold = kThreshold;
  run.segment.contour.band = kBand;
  run.skip_failed_regions = true;
  run.memory_bytes = o.memory;
  auto out = RunSolidUpdate(**store, run);
  if (!out.ok()) {
    std::fprintf(stderr, "update: %s\n", out.status().ToString().c_str());
    return -1;
  }
  json doc = {
      {"sector_vertices", out->sector_vertices}, {"sector_triangles", out->sector_triangles},
      {"model_triangles", out->model_triangles}, {"h_triangles", out->h.mesh.triangles.size()},
      {"volume_before", out->h.volume_before},   {"volume_after", out->h.volume_after}};
  for (const StageTime& s : out->stages)
    doc["stages"].push_back(
        {{"stage", s.stage}, {"seconds", s.seconds}, {"cpu_seconds", s.cpu_seconds}});
  std::size_t applied = 0;
  for (const RegionOutcome& r : out->regions) {
    doc["regions"].push_back({{"side", std::string(RegionSideName(r.patch.side))},
                              {"vertices", r.patch.vertices},
                              {"g_triangles", r.closing.triangles},
                              {"solid_faces", r.solid_faces},
                              {"volume_changed", r.change.volume},
                              {"error", r.error}});
  }
  std::vector<std::string> sides;
  for (const TriangleMesh& g : out->closed) {
    const Status written =
        WriteSolidMesh(g, (run_dir / ("g-" + std::to_string(applied) + ".off")).string(), "G*", 15);
    if (!written.ok()) return -1;
    ++applied;
  }
  for (const RegionOutcome& r : out->regions)
    if (r.closing.triangles > 0) sides.emplace_back(RegionSideName(r.patch.side));
  doc["applied_sides"] = sides;
  return WriteJson(run_dir / "stages.json", doc) ? static_cast<long long>(out->sector_triangles)
                                                 : -1;
}

// Stage 8 alone in this (child) process: S and the G* read, UpdateSolid, H to STEP.
long long StageEight(const Options& o, const fs::path& run_dir) {
  std::ifstream in(run_dir / "stages.json");
  const json stages = json::parse(in, nullptr, false);
  if (stages.is_discarded()) return -1;
  auto start = Clock::now();
  auto model = ReadSolidMesh((fs::path(o.dir) / "base" / "s.off").string());
  if (!model.ok()) return -1;
  std::vector<UpdateRegion> regions;
  for (std::size_t k = 0; k < stages.at("applied_sides").size(); ++k) {
    auto g = ReadSolidMesh((run_dir / ("g-" + std::to_string(k) + ".off")).string());
    if (!g.ok()) return -1;
    auto side = ParseRegionSide(stages["applied_sides"][k].get<std::string>());
    if (!side.ok()) return -1;
    regions.push_back({std::move(g->mesh), *side, "region " + std::to_string(k)});
  }
  const double read_seconds = Since(start);
  start = Clock::now();
  std::clock_t cpu = std::clock();
  SolidUpdateOptions options;
  options.skip_untouched = true;
  auto h = UpdateSolid(model->mesh, regions, options);
  const double boolean_seconds = Since(start);
  const double boolean_cpu = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
  if (!h.ok()) {
    std::fprintf(stderr, "stage 8: %s\n", h.status().ToString().c_str());
    return -1;
  }
  start = Clock::now();
  cpu = std::clock();
  const std::pair<std::string, const TriangleMesh*> part{"H", &h->mesh};
  auto written = WriteSolidParts({&part, 1}, (run_dir / "h.step").string(), false, "H");
  const double step_seconds = Since(start);
  const double step_cpu = static_cast<double>(std::clock() - cpu) / CLOCKS_PER_SEC;
  if (!written.ok()) {
    std::fprintf(stderr, "H to STEP: %s\n", written.status().ToString().c_str());
    return -1;
  }
  json doc = {{"read_seconds", read_seconds},
              {"boolean_seconds", boolean_seconds},
              {"boolean_cpu_seconds", boolean_cpu},
              {"step_seconds", step_seconds},
              {"step_cpu_seconds", step_cpu},
              {"step_faces", written->step_faces.at(0)},
              {"h_triangles", h->mesh.triangles.size()},
              {"volume_after", h->volume_after}};
  return WriteJson(run_dir / "stage8.json", doc) ? 1 : -1;
}

json ReadJson(const fs::path& path) {
  std::ifstream in(path);
  return json::parse(in, nullptr, false);
}

}  // namespace

int main(int argc, char** argv) {
  // Line-buffered, so that no line is pending when a phase forks (a child flushing the copy
  // would print it twice).
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  Options o;
  o.dir = (fs::temp_directory_path() / "asbuilt-table51").string();
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string arg = argv[i], value = argv[i + 1];
    if (arg == "--grid") {
      o.grid = value;
    } else if (arg == "--dir") {
      o.dir = value;
    } else if (arg == "--memory") {
      auto bytes = ParseByteSize(value);
      if (!bytes.ok()) return 2;
      o.memory = *bytes;
    } else if (arg == "--threads") {
      o.threads = static_cast<unsigned>(std::stoul(value));
    } else if (arg == "--repeat") {
      o.repeat = std::max(1, std::stoi(value));
    } else if (arg == "--remesh") {
      o.remesh = std::stod(value);
    } else {
      std::fprintf(stderr,
                   "usage: %s [--grid COLSxROWS] [--dir DIR] [--memory SIZE] [--threads N] "
                   "[--repeat R] [--remesh EDGE]\n",
                   argv[0]);
      return 2;
    }
  }
  if (argc % 2 == 0) return 2;
  if (!MakeData(o)) return 1;
  const fs::path run_dir = fs::path(o.dir) / "run";
  json best;
  double best17 = 1e300, best8 = 1e300, best8_step = 1e300;
  double cpu17 = 1e300, cpu8 = 1e300, cpu8_step = 1e300;
  long peak17 = 0, peak8 = 0;
  json last;
  for (int round = 0; round < o.repeat; ++round) {
    fs::remove_all(run_dir);
    fs::create_directories(run_dir);
    fs::copy(fs::path(o.dir) / "base" / "archive", run_dir / "archive",
             fs::copy_options::recursive);
    const bench::Phase a = bench::RunChild([&] {
      std::unique_ptr<oneapi::tbb::global_control> limit;
      if (o.threads > 0)
        limit = std::make_unique<oneapi::tbb::global_control>(
            oneapi::tbb::global_control::max_allowed_parallelism, o.threads);
      return StagesOneToEight(o, run_dir);
    });
    if (a.items < 0) return 1;
    const bench::Phase b = bench::RunChild([&] { return StageEight(o, run_dir); });
    if (b.items < 0) return 1;
    const json stages = ReadJson(run_dir / "stages.json"),
               eight = ReadJson(run_dir / "stage8.json");
    double s17 = 0, s8 = 0, c17 = 0;
    for (const json& s : stages.at("stages")) {
      const std::string name = s.at("stage");
      (name.rfind("8", 0) == 0 ? s8 : s17) += s.at("seconds").get<double>();
      if (name.rfind("8", 0) != 0) c17 += s.at("cpu_seconds").get<double>();
    }
    cpu17 = std::min(cpu17, c17);
    cpu8 = std::min(cpu8, eight.at("boolean_cpu_seconds").get<double>());
    cpu8_step = std::min(cpu8_step, eight.at("boolean_cpu_seconds").get<double>() +
                                        eight.at("step_cpu_seconds").get<double>());
    std::printf("%s\n", json{{"bench", "table51_round"},
                             {"round", round},
                             {"stages_1_8", stages},
                             {"stages_1_7_seconds", s17},
                             {"stage_8_in_run_seconds", s8},
                             {"child_seconds", a.seconds},
                             {"child_cpu_seconds", a.cpu_seconds},
                             {"child_peak_rss_mib", a.peak_rss_kib / 1024.0},
                             {"stage_8", eight},
                             {"stage_8_child_seconds", b.seconds},
                             {"stage_8_child_cpu_seconds", b.cpu_seconds},
                             {"stage_8_child_peak_rss_mib", b.peak_rss_kib / 1024.0}}
                            .dump()
                            .c_str());
    if (s17 < best17) {
      best17 = s17;
      best = stages;
    }
    best8 = std::min(best8, eight.at("boolean_seconds").get<double>());
    best8_step = std::min(best8_step, eight.at("boolean_seconds").get<double>() +
                                          eight.at("step_seconds").get<double>());
    peak17 = std::max(peak17, a.peak_rss_kib);
    peak8 = std::max(peak8, b.peak_rss_kib);
    last = stages;
  }
  const double memory_mib = static_cast<double>(o.memory) / (1 << 20);
  const json summary = {
      {"bench", "table51"},
      {"grid", o.grid},
      {"sector_triangles", last.at("sector_triangles")},
      {"seed_triangles", kSeedTriangles},
      {"stages_1_7_seconds", best17},
      {"seed_stages_1_7_seconds", kSeedStages17 * 60},
      {"stages_1_7_cpu_seconds", cpu17},
      {"stage_8_seconds", best8},
      {"stage_8_cpu_seconds", cpu8},
      {"stage_8_with_step_cpu_seconds", cpu8_step},
      {"stage_8_with_step_seconds", best8_step},
      {"seed_stage_8_seconds", kSeedStage8 * 60},
      {"peak_rss_mib_stages_1_8", peak17 / 1024.0},
      {"peak_rss_mib_stage_8", peak8 / 1024.0},
      {"memory_mib", memory_mib},
      {"within_memory", peak17 / 1024.0 <= memory_mib && peak8 / 1024.0 <= memory_mib},
      {"meets_target", best17 < 10 && best8 < 10},
      {"best_round_stages", best.at("stages")}};
  std::printf("%s\n", summary.dump().c_str());
  std::fprintf(stderr,
               "Table 5.1 (seed 001, Hypostyle Hall, 215 492 triangles, 8-core i7) against this "
               "machine (%s, sector of %llu triangles, best of %d; wall, CPU):\n"
               "  stages 1-7: seed %.2f min, asbuilt %.2f s, CPU %.2f s (%.0fx), target < 10 s\n"
               "  stage 8:    seed %.2f min, asbuilt %.2f s, CPU %.2f s (%.0fx); with H written "
               "as STEP %.2f s, CPU %.2f s; target < 10 s\n"
               "  peak RSS %.0f MiB (stages 1-8), %.0f MiB (stage 8 alone), --memory %.0f MiB\n",
               o.grid.c_str(), last.at("sector_triangles").get<unsigned long long>(), o.repeat,
               kSeedStages17, best17, cpu17, kSeedStages17 * 60 / best17, kSeedStage8, best8, cpu8,
               kSeedStage8 * 60 / best8, best8_step, cpu8_step, peak17 / 1024.0, peak8 / 1024.0,
               memory_mib);
  for (const json& s : best.at("stages"))
    std::fprintf(stderr, "    %-24s %8.3f s, CPU %8.3f s\n",
                 s.at("stage").get<std::string>().c_str(), s.at("seconds").get<double>(),
                 s.at("cpu_seconds").get<double>());
  return 0;
}
