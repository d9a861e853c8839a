#include "tests/support/station_pair.hpp"

#include <oneapi/tbb/task_arena.h>

#include <chrono>

#include "algorithms/normals.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/visit/visitor_job.hpp"
#include "tools/simulator/builtin_scenes.hpp"
#include "tools/simulator/simulator.hpp"
#include "tools/simulator/survey_layout.hpp"

namespace asbuilt::testing {
namespace {

double SecondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// spec.layout "survey": PlanSurvey (around, with sphere targets between neighbours).
Status Simulate(const std::string& ptx, const StationPairSpec& spec) {
  ASBUILT_ASSIGN_OR_RETURN(sim::Scene scene, sim::BuiltinScene(spec.scene));
  sim::ScannerSettings settings = scene.scanner;
  settings.columns = spec.columns;
  settings.rows = spec.rows;
  ASBUILT_RETURN_IF_ERROR(settings.Validate());
  if (spec.layout != "area" && spec.layout != "around" && spec.layout != "survey")
    return Status::InvalidArgument("layout '" + spec.layout + "': area, around or survey");
  ASBUILT_ASSIGN_OR_RETURN(std::vector<sim::Station> stations,
                           spec.layout == "survey" ? sim::PlanSurvey(scene, spec.stations, settings)
                           : spec.layout == "around"
                               ? sim::PlaceStationsAround(scene, spec.stations, settings)
                               : sim::PlaceStations(scene, spec.stations, settings));
  for (sim::Station& station : stations) {
    station.scanner.columns = spec.columns;
    station.scanner.rows = spec.rows;
  }
  ASBUILT_ASSIGN_OR_RETURN(std::unique_ptr<sim::FileSink> sink, sim::FileSink::Open(ptx));
  sim::SimulationOptions options;
  options.seed = spec.seed;
  Result<std::vector<sim::StationStats>> stats = Status::Internal("simulation did not run");
  oneapi::tbb::task_arena arena(static_cast<int>(spec.threads));
  arena.execute([&] { stats = sim::Simulate(scene, stations, options, *sink, nullptr); });
  if (!stats.ok()) return stats.status();
  return sink->Close();
}

}  // namespace

Result<StationPair> MakeStationPair(const std::string& directory, const StationPairSpec& spec) {
  StationPair pair;
  pair.archive = directory + "/archive";
  const std::string ptx = directory + "/pair.ptx";
  auto start = std::chrono::steady_clock::now();
  ASBUILT_RETURN_IF_ERROR(Simulate(ptx, spec));
  pair.simulate_seconds = SecondsSince(start);

  start = std::chrono::steady_clock::now();
  IngestOptions ingest;
  ingest.archive = pair.archive;
  ingest.files = {ptx};
  ingest.tile_size = spec.tile_size;
  ingest.threads = spec.threads;
  ingest.progress = ProgressMode::kNone;
  ASBUILT_RETURN_IF_ERROR(Ingest(ingest, nullptr).status());
  pair.ingest_seconds = SecondsSince(start);

  start = std::chrono::steady_clock::now();
  NormalsVisitor normals(5);
  VisitorJobOptions job;
  job.archive = pair.archive;
  job.threads = spec.threads;
  job.progress = ProgressMode::kNone;
  ASBUILT_RETURN_IF_ERROR(RunVisitorJob(job, {&normals}, nullptr).status());
  pair.normals_seconds = SecondsSince(start);

  StoreOptions read;
  read.read_only = true;
  ASBUILT_ASSIGN_OR_RETURN(pair.store, OpenArchive(pair.archive, read));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(*pair.store));
  if (scans.size() < 2)
    return Status::Internal("the simulated pair ingested as fewer than 2 scans");
  pair.target = scans[0];
  pair.source = scans[1];
  ASBUILT_ASSIGN_OR_RETURN(const RigidTransform world_from_source, FromPose(pair.source.pose));
  ASBUILT_ASSIGN_OR_RETURN(const RigidTransform world_from_target, FromPose(pair.target.pose));
  pair.truth = Compose(Inverse(world_from_target), world_from_source);
  return pair;
}

}  // namespace asbuilt::testing
