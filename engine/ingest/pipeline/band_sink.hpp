// BandSink: what the two sinks of the ingest paths share (lattice_sink.hpp for structured scans,
// binned_sink.hpp for unstructured clouds): a closed band of cells (BandUnit) is cut into tiles
// and encoded (Finish, any thread), its statistics are merged and it is committed in order with
// the ledger record (Commit, through the ScanWriter), and the band that ends the grid publishes
// the scan. EmitColumns runs the same two stages for placements that fill a whole group of bands
// before any is cut (a binned grid, a spilled group, an indexed scan's whole grid): a tile column
// at a time, several cut and encoded at once, committed in column order.
// A derived sink places points into bands (PassStages::Decode and Place) and completes the scan
// record before it is published (Complete).
// Thread-safety: as PassStages; EmitColumns from one thread at a time.
#pragma once

#include <oneapi/tbb/task_arena.h>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "engine/ingest/pipeline/band_cutter.hpp"
#include "engine/ingest/pipeline/reader_pass.hpp"
#include "engine/ingest/pipeline/scan_writer.hpp"

namespace asbuilt {

struct BandSinkSettings {
  TileCut cut;  // scan id, tile size, quantum, pose, empty tiles
  int zstd_level = 1;
  unsigned threads = 2;
  std::string name;                        // how messages call the file
  std::string invalid_reason = "invalid";  // the reader's (CloudHeader::invalid_reason)
};

// The error of a scan interrupted by the cancel flag before it was published: the driver
// restarts (or, PTX, resumes) it on the rerun.
Status ScanInterrupted(const std::string& name);

class BandSink : public PassStages {
 public:
  // `scan` carries everything but its statistics (grid, pose, colour, names); `resumed` the
  // statistics of bands committed before (a resumed PTX scan).
  BandSink(const BandSinkSettings& settings, ScanInfo scan, const ScanStats& resumed,
           ScanWriter& writer, tbb::task_arena& arena, const std::atomic<bool>* cancel);

  Status Finish(BandUnit& unit) override;
  Status Commit(BandUnit& unit) override;
  // Finish and Commit on the calling thread.
  Status FinishAndCommit(BandUnit unit);
  // Columns [first_column, end_column) of `band` (all its rows), a tile column at a time.
  // kCancelled (Interrupted()) when the cancel flag stops it before the end.
  Status EmitColumns(std::shared_ptr<const CellBand> band, std::uint32_t first_column,
                     std::uint32_t end_column);

  // The scan as published (complete once published() is true).
  const ScanInfo& scan() const { return scan_; }
  bool published() const { return published_; }
  std::uint64_t points_committed() const { return points_committed_; }  // by this run
  Status Interrupted() const { return ScanInterrupted(settings_.name); }

 protected:
  // Completes the scan record (the angles) before it is published with the last band;
  // scan.stats holds the statistics of every band by then.
  virtual void Complete(ScanInfo& /*scan*/) {}

  // The bytes of a point's attribute record (settings_.cut.attributes; 0: none).
  std::uint32_t attribute_bytes() const { return settings_.cut.attributes.record_bytes(); }
  const BandSinkSettings settings_;
  ScanInfo scan_;
  tbb::task_arena& arena_;
  const std::atomic<bool>* cancel_;

 private:
  ScanWriter& writer_;
  ScanStats stats_;  // of the bands committed
  bool published_ = false;
  std::uint64_t points_committed_ = 0;
};

}  // namespace asbuilt
