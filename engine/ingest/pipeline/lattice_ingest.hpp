// LatticeIngest: a structured scan into tiles that keep its lattice (lattice_sink.hpp), in
// bounded memory, choosing where its open cells are held against a quarter of --memory (32 bytes
// a cell):
//   - PTX (column-major): bands of T columns, streamed in one pass; a resumed scan starts at the
//     band after the last committed one, with the ledger's statistics and angle estimate;
//   - organized PCD (row-major): a first pass fits the pinhole camera of the picture
//     (pinhole_estimate.hpp) and, when one fits, turns the scanner frame to it and gives the scan
//     that lattice; then bands of T rows; no nominal angles;
//   - indexed E57: the whole grid when it fits, in one pass, any order; otherwise a cheap first
//     pass reads only the index fields (PointReader::SetIndicesOnly) and finds the order: bands
//     of T columns when the points come band by band of columns (the usual order of terrestrial
//     scanners), of T rows when they come by rows, spill files of column-band groups in any other
//     order. A float intensity without limits is scaled like the binned path's, from its maximum
//     in a first pass over all fields. Nominal angles are estimated when a column's sample fits
//     a sixteenth of the budget.
// Thread-safety: one call at a time per archive.
#pragma once

#include <functional>
#include <string>

#include "engine/ingest/pipeline/cloud_frame.hpp"
#include "engine/ingest/pipeline/lattice_sink.hpp"
#include "engine/ingest/pipeline/scan_ingest.hpp"
#include "engine/ingest/pipeline/scan_writer.hpp"

namespace asbuilt {

class LatticeIngest {
 public:
  explicit LatticeIngest(ScanJob job);

  Result<ScanIngestResult> Run();

 private:
  // The lattice's grid against the tile size and the memory budget.
  Status CheckLattice() const;
  // What the first pass over an indexed scan finds: whether the band of columns, or of rows, that
  // the points fall in never goes back; the float intensity's maximum.
  struct CellOrder {
    bool by_columns = true, by_rows = true;
    float intensity_max = 0;
  };
  // A first pass over the reader's batches (progress in bytes, cancel), rewound after.
  Status FirstPass(const std::function<void(const PointBatch&)>& visit);
  // Organized clouds: the first pass, fitting the camera; with one, the frame turned to it. What
  // came of the fit goes into camera_note_.
  Status FindCamera(LatticeLayout& layout);
  // Indexed scans: the first pass, when one is needed, and the placement it allows.
  Status PlanIndexed(LatticeLayout& layout);
  Status FindOrder(bool need_scale, CellOrder& order);
  Status BandTooLarge(bool columns) const;

  ScanJob job_;
  const std::uint64_t budget_;  // a quarter of --memory
  std::string camera_note_;
};

}  // namespace asbuilt
