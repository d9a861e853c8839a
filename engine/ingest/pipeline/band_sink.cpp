#include "engine/ingest/pipeline/band_sink.hpp"

#include <oneapi/tbb/parallel_pipeline.h>

#include <algorithm>

#include "engine/ingest/pipeline/scan_stats.hpp"
#include "engine/run/first_error.hpp"

namespace asbuilt {

BandSink::BandSink(const BandSinkSettings& settings, ScanInfo scan, const ScanStats& resumed,
                   ScanWriter& writer, tbb::task_arena& arena, const std::atomic<bool>* cancel)
    : settings_(settings),
      scan_(std::move(scan)),
      arena_(arena),
      cancel_(cancel),
      writer_(writer),
      stats_(resumed) {}

Status BandSink::Finish(BandUnit& unit) {
  std::vector<PointTile> tiles;
  std::vector<LayerTile> attribute_tiles;
  const Status cut = CutTiles(*unit.band, unit.first_column, unit.end_column, settings_.cut,
                              unit.stats, tiles, &attribute_tiles);
  if (!cut.ok())
    return cut.WithContext(unit.line ? settings_.name + ": line " + std::to_string(unit.line)
                                     : settings_.name);
  // Every cell of the unit without a point is a no-return (an empty cell of the grid).
  const std::uint64_t cells =
      std::uint64_t{unit.end_column - unit.first_column} * unit.band->height();
  unit.stats.no_return = cells - (unit.stats.points - unit.stats.stacked);
  ASBUILT_ASSIGN_OR_RETURN(unit.encoded, EncodeTiles(tiles, settings_.zstd_level, attribute_tiles));
  unit.band.reset();  // cut: the cells are no longer needed
  return Status::Ok();
}

Status BandSink::Commit(BandUnit& unit) {
  MergeStats(stats_, unit.stats);
  // Units come in grid order; the one that reaches the last column and the last row ends it.
  const bool last = unit.end_column == scan_.columns && unit.end_row == scan_.rows;
  if (last) {
    scan_.stats = stats_;
    Complete(scan_);
  }
  if (unit.mark) unit.mark->stats = stats_;
  const std::uint64_t points = unit.encoded.points;
  ASBUILT_RETURN_IF_ERROR(writer_.Commit(std::move(unit.encoded), last ? &scan_ : nullptr,
                                         unit.mark ? &*unit.mark : nullptr));
  points_committed_ += points;
  published_ = published_ || last;
  return Status::Ok();
}

Status BandSink::FinishAndCommit(BandUnit unit) {
  arena_.execute([&] { unit.status = Finish(unit); });
  ASBUILT_RETURN_IF_ERROR(unit.status);
  return Commit(unit);
}

Status BandSink::EmitColumns(std::shared_ptr<const CellBand> band, std::uint32_t first_column,
                             std::uint32_t end_column) {
  using Ptr = std::shared_ptr<BandUnit>;
  const std::uint32_t tile = settings_.cut.tile_size;
  std::uint32_t next = first_column;       // first stage only
  std::uint32_t committed = first_column;  // last stage only: [first_column, committed) are done
  FirstError error;
  arena_.execute([&] {
    tbb::parallel_pipeline(
        2 * std::size_t{std::max(1u, settings_.threads)} + 1,
        tbb::make_filter<void, Ptr>(tbb::filter_mode::serial_in_order,
                                    [&](tbb::flow_control& control) -> Ptr {
                                      if (next >= end_column || error.failed() ||
                                          CancelRequested(cancel_)) {
                                        control.stop();
                                        return nullptr;
                                      }
                                      auto unit = std::make_shared<BandUnit>(BandUnit::Of(
                                          band, next, std::min(end_column, next + tile)));
                                      next = unit->end_column;
                                      return unit;
                                    }) &
            tbb::make_filter<Ptr, Ptr>(tbb::filter_mode::parallel,
                                       [&](Ptr unit) {
                                         unit->status = Finish(*unit);
                                         return unit;
                                       }) &
            tbb::make_filter<Ptr, void>(tbb::filter_mode::serial_in_order, [&](Ptr unit) {
              if (error.failed()) return;
              const Status status = unit->status.ok() ? Commit(*unit) : unit->status;
              if (!status.ok()) error.Set(status);
              committed = unit->end_column;
            }));
  });
  ASBUILT_RETURN_IF_ERROR(error.status());
  // A cancel seen after the first stage had handed out the last columns interrupts nothing: they
  // were finished and committed (the scan published with the last one).
  if (CancelRequested(cancel_) && committed < end_column) return Interrupted();
  return Status::Ok();
}

Status ScanInterrupted(const std::string& name) {
  return Status::Cancelled(name +
                           ": interrupted; rerun the same command to resume (the unfinished "
                           "scan starts over)");
}

}  // namespace asbuilt
