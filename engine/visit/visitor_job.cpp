#include "engine/visit/visitor_job.hpp"

#include <algorithm>
#include <chrono>

#include "engine/jobs/job.hpp"
#include "engine/run/archive_lock.hpp"
#include "engine/tiles/layer_writer.hpp"
#include "engine/tiles/scan_reader.hpp"

namespace asbuilt {
namespace {

std::string TaskName(const std::vector<const Visitor*>& visitors) {
  std::string task;
  for (const Visitor* visitor : visitors)
    task += (task.empty() ? "" : "+") + visitor->name();
  return task;
}

SchedulerOptions Scheduling(const VisitorJobOptions& options, ProgressReporter& progress,
                            const std::atomic<bool>* cancel) {
  SchedulerOptions scheduler;
  scheduler.threads = options.threads;
  scheduler.memory_bytes = options.memory_bytes;
  scheduler.max_tiles_in_flight = options.max_tiles_in_flight;
  scheduler.progress = &progress;
  scheduler.cancel = cancel;
  return scheduler;
}

// The layer jobs `visitors` write, as the scheduler records them.
std::vector<LayerJob> LayerJobs(const std::vector<const Visitor*>& visitors) {
  std::vector<LayerJob> jobs;
  for (const Visitor* visitor : visitors)
    jobs.push_back(
        {visitor->output(), visitor->output_kind(), visitor->name(), visitor->parameters()});
  return jobs;
}

// The band's tiles with points, counted as done: what a band whose scan is finished reports.
Result<std::uint64_t> BandTiles(const TileStore& home, const ScanInfo& scan, std::uint32_t begin,
                                std::uint32_t end) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  ASBUILT_ASSIGN_OR_RETURN(ReadSnapshot snapshot, home.Snapshot());
  const ScanReader reader(snapshot, scan, grid, {});
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<bool> present, reader.PresentTiles(kPointsLayer));
  std::uint64_t tiles = 0;
  for (std::uint32_t i = begin * grid.tile_cols(); i < end * grid.tile_cols(); ++i)
    tiles += i < present.size() && present[i];
  return tiles;
}

}  // namespace

Result<VisitorJobReport> RunVisitorJob(const VisitorJobOptions& options,
                                       const std::vector<const Visitor*>& visitors,
                                       const std::atomic<bool>* cancel) {
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(options.archive, StoreOptions{}));
  return RunVisitorJob(*store, options, visitors, cancel, nullptr);
}

Result<VisitorJobReport> RunVisitorJob(TileStore& store, const VisitorJobOptions& options,
                                       const std::vector<const Visitor*>& visitors,
                                       const std::atomic<bool>* cancel,
                                       const VisitorJobObserver* observer) {
  const std::string& archive = store.directory();
  const std::string task = TaskName(visitors);
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock, ArchiveLock::Acquire(archive, task));
  ASBUILT_ASSIGN_OR_RETURN(std::vector<ScanInfo> scans, SelectScans(store, options.scan));
  if (!options.scan_ids.empty())
    std::erase_if(scans, [&](const ScanInfo& scan) {
      return std::find(options.scan_ids.begin(), options.scan_ids.end(), scan.id) ==
             options.scan_ids.end();
    });
  VisitorJobReport report;
  for (std::size_t index = 0; index < scans.size(); ++index) {
    const ScanInfo& scan = scans[index];
    ScanProgress progress(observer, options.progress, task, scan, index, scans.size(), 0, "points");
    const SchedulerOptions scheduler = Scheduling(options, progress.reporter(), cancel);
    const auto started = std::chrono::steady_clock::now();
    auto stats = RunVisitors(store, scan, visitors, scheduler);
    progress.Finish();
    if (!stats.ok()) return stats.status();
    report.scans.push_back(
        {scan, *stats,
         std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()});
  }
  return report;
}

Result<VisitorJobScan> RunVisitorBand(const TileStore& home, TileStore& band_store,
                                      std::uint32_t scan_id, std::uint32_t row_begin,
                                      std::uint32_t row_end, std::uint64_t band_points,
                                      const VisitorJobOptions& options,
                                      const std::vector<const Visitor*>& visitors,
                                      const std::atomic<bool>* cancel,
                                      const VisitorJobObserver* observer) {
  const std::string task = TaskName(visitors);
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock,
                           ArchiveLock::Acquire(band_store.directory(), task));
  std::optional<ScanInfo> scan;
  bool finished = false;
  {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, home.Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(scan, ReadScan(snapshot, scan_id));
    if (!scan)
      return Status::NotFound(home.directory() + ": holds no scan " + std::to_string(scan_id));
    ASBUILT_ASSIGN_OR_RETURN(finished, LayerJobsComplete(snapshot, *scan, LayerJobs(visitors)));
  }
  VisitorJobScan done{*scan, {}, 0, row_begin, row_end};
  ScanInfo shown = *scan;  // progress counts the band's share of the scan's points
  shown.stats.points = band_points;
  ScanProgress progress(observer, options.progress, task, shown, 0, 1, 0, "points");
  const auto started = std::chrono::steady_clock::now();
  if (finished) {
    ASBUILT_ASSIGN_OR_RETURN(done.stats.tiles, BandTiles(home, *scan, row_begin, row_end));
    done.stats.tiles_done_before = done.stats.tiles;
    progress.reporter().SetTotal(done.stats.tiles);
    progress.reporter().Advance(done.stats.tiles, 0);
  } else {
    SchedulerOptions scheduler = Scheduling(options, progress.reporter(), cancel);
    scheduler.source = &home;
    scheduler.row_begin = row_begin;
    scheduler.row_end = row_end;
    ASBUILT_ASSIGN_OR_RETURN(done.stats, RunVisitors(band_store, *scan, visitors, scheduler));
  }
  progress.Finish();
  done.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return done;
}

}  // namespace asbuilt
