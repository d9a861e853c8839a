#include "tests/engine/api/test_job.hpp"

#include <chrono>
#include <nlohmann/json.hpp>
#include <thread>

#include "engine/run/first_error.hpp"
#include "engine/visit/scheduler.hpp"
#include "index/tile_grid.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"
#include "tests/engine/api/test_visitor.hpp"

namespace asbuilt::testing {
namespace {

constexpr ParameterSpec kCountParameters[] = {
    {.name = "delay_ms",
     .type = ParameterType::kInteger,
     .default_text = "0",
     .help = "Time taken per tile, milliseconds",
     .min = 0,
     .max = 10000},
};

// The tiles of one scan's points layer and their points, one tile after the other.
Result<nlohmann::json> CountScan(const JobContext& context, const ScanInfo& scan, std::size_t index,
                                 std::size_t scans) {
  ASBUILT_ASSIGN_OR_RETURN(
      const TileGrid grid,
      TileGrid::Create(scan.columns, scan.rows, scan.tile_size, scan.azimuth_wraps));
  ScanProgress progress(context.observer, context.options.progress, "count_tiles", scan, index,
                        scans, grid.tile_count());
  std::uint64_t tiles = 0, points = 0;
  for (std::uint16_t row = 0; row < grid.tile_rows(); ++row)
    for (std::uint16_t col = 0; col < grid.tile_cols(); ++col) {
      if (CancelRequested(context.cancel)) return Status::Cancelled("count_tiles cancelled");
      std::this_thread::sleep_for(
          std::chrono::milliseconds(context.parameters.Integer("delay_ms")));
      ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, context.store.Snapshot());
      ASBUILT_ASSIGN_OR_RETURN(
          const auto blob,
          snapshot.Get(Db::kTiles, EncodeTileKey({scan.id, kPointsLayer, row, col})));
      if (blob) {
        ASBUILT_ASSIGN_OR_RETURN(const PointTile tile, DecodePointTile(*blob));
        ++tiles;
        points += tile.size();
      }
      progress.reporter().Advance(1);
    }
  return nlohmann::json{{"scan", scan.id}, {"tiles", tiles}, {"points", points}};
}

Result<JobResult> CountTiles(const JobContext& context) {
  ASBUILT_ASSIGN_OR_RETURN(const auto scans, SelectScans(context.store, context.options.scan));
  nlohmann::json out{{"scans", nlohmann::json::array()}};
  JobResult result;
  for (std::size_t i = 0; i < scans.size(); ++i) {
    ASBUILT_ASSIGN_OR_RETURN(nlohmann::json scan, CountScan(context, scans[i], i, scans.size()));
    result.summary += "scan " + std::to_string(scans[i].id) + ": " +
                      std::to_string(scan["tiles"].get<std::uint64_t>()) + " tiles\n";
    out["scans"].push_back(std::move(scan));
  }
  result.json = out.dump();
  return result;
}

constexpr ParameterSpec kCopyParameters[] = {
    {.name = "scale",
     .type = ParameterType::kNumber,
     .default_text = "1",
     .help = "Factor of the copied intensity",
     .min = 0,
     .max = 1000},
};

Result<JobResult> CopyLayer(const JobContext& context) {
  ParameterTexts texts;
  texts.Set("scale", std::to_string(context.parameters.Number("scale")));
  ASBUILT_ASSIGN_OR_RETURN(auto visitor, MakeVisitor(TestVisitors(), "copy_intensity", texts));
  ASBUILT_ASSIGN_OR_RETURN(const auto scans, SelectScans(context.store, context.options.scan));
  nlohmann::json out{{"scans", nlohmann::json::array()}};
  for (const ScanInfo& scan : scans) {
    SchedulerOptions scheduler;
    scheduler.threads = context.options.threads;
    scheduler.memory_bytes = context.options.memory_bytes;
    scheduler.cancel = context.cancel;
    ASBUILT_ASSIGN_OR_RETURN(const VisitorPassStats stats,
                             RunVisitors(context.store, scan, {visitor.get()}, scheduler));
    out["scans"].push_back({{"scan", scan.id}, {"tiles_visited", stats.tiles_visited}});
  }
  return JobResult{out.dump(), "copied\n"};
}

constexpr JobEntry kTable[] = {
    {"count_tiles", "counts the tiles and points of the chosen scans, taking `delay_ms` a tile",
     false, kCountParameters, CountTiles},
    {"copy_layer", "copies the intensity (times `scale`) into layer intensity_copy", true,
     kCopyParameters, CopyLayer},
};

}  // namespace

std::span<const JobEntry> TestJobs() {
  return kTable;
}

}  // namespace asbuilt::testing
