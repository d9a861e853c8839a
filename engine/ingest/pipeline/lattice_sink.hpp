// LatticeSink: the one sink of structured scans — PTX (column-major), organized PCD (row-major)
// and indexed E57 (every point names its cell) — keeping the lattice exactly: grid column and row
// are the point's own; cells no point names are no-return cells; a second point for a cell (an
// indexed scan's other return, a duplicate) is stacked behind the nearer (cell_band.hpp).
//
// Owns: where the open cells are held (the Placement, chosen by lattice_ingest.hpp):
//   - kColumnBands: one band of T columns open at a time, closed when the points move past it
//     (column-major input closes it as its last cell fills, so a PTX band ends at its chunk's end
//     and its unit carries the ledger's resume mark);
//   - kRowBands: one band of T rows open at a time (row-major input, as an organized PCD);
//   - kWhole: the whole grid, emitted after the pass;
//   - kSpill: spill files of column-band groups (spill_groups.hpp), emitted group by group.
// Also the nominal angles (nominal_angles.hpp) and the 16-bit intensity (scaled for a float
// intensity without limits, clamped to 0..1 and counted).
// Memory: a band of T × rows (or T × columns) cells, 32 bytes each (plus the attribute record),
// plus the bands in flight; the whole grid for kWhole; the spill groups' bands for kSpill.
// Thread-safety: as PassStages.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "engine/ingest/pipeline/band_sink.hpp"
#include "engine/ingest/pipeline/cloud_frame.hpp"
#include "engine/ingest/pipeline/nominal_angles.hpp"
#include "engine/ingest/pipeline/spill_groups.hpp"

namespace asbuilt {

enum class Placement { kWhole, kColumnBands, kRowBands, kSpill };
const char* PlacementName(Placement placement);  // "whole grid", "column bands", ...

struct LatticeLayout {
  Lattice order = Lattice::kColumnMajor;  // how a point's cell is known
  Placement placement = Placement::kColumnBands;
  std::uint32_t start_column = 0;  // a resumed scan's first column (a band boundary)
  float intensity_scale = 1.0f;
  bool colour_from_first_batch = false;           // PTX: decided by the first batch's lines
  bool angles = true;                             // estimate the nominal angles
  std::optional<PinholeCamera> camera;            // an organized cloud's camera: its lattice
  bool resumable = false;                         // units carry resume marks (PTX)
  std::optional<SpillGroups> spill;               // kSpill: the groups, opened
  std::uint64_t data_offset = 0, data_bytes = 0;  // the reader's (ByteProgress)
};

class LatticeSink final : public BandSink {
 public:
  // `scan` carries columns, rows and the rest but the statistics; `resumed_*` restore a resumed
  // scan's committed state.
  LatticeSink(const BandSinkSettings& settings, ScanInfo scan, LatticeLayout layout,
              const CloudFrame& frame, const ScanStats& resumed_stats,
              const AngleEstimate& resumed_angles, ScanWriter& writer, tbb::task_arena& arena,
              const std::atomic<bool>* cancel, ProgressReporter* reporter);

  Status Decode(PointBatch& batch) override;
  Status Place(PointBatch& batch, std::vector<BandUnit>& closed) override;
  // After the pass: what is still open or spilled, to the end of the grid (the last band
  // publishes the scan).
  Status Close();

  std::uint64_t input_points() const { return input_points_; }  // valid points placed
  std::uint64_t clamped_intensity() const { return clamped_; }

 private:
  void Complete(ScanInfo& scan) override;
  Status PlaceInOrder(const PointBatch& batch, std::vector<BandUnit>& closed);
  Status PlaceIndexed(const PointBatch& batch, std::vector<BandUnit>& closed);
  // The band of the placement whose first column (or row) is `first`.
  std::shared_ptr<CellBand> BandAt(std::uint32_t first) const;
  // Closes the open band into `closed` and opens the next (if the grid goes on).
  void CloseOpen(const PointBatch* batch, std::vector<BandUnit>& closed);
  // The extent the streaming placement moves along (columns or rows), and the open band's first.
  std::uint32_t Extent() const;
  std::uint32_t OpenFirst() const;
  const std::uint8_t* Colour(const PointBatch& batch, std::size_t i) const;
  const std::uint8_t* Attributes(const PointBatch& batch, std::size_t i) const;  // or nullptr

  LatticeLayout layout_;
  const CloudFrame frame_;
  ByteProgress bytes_;
  NominalAngles angles_;
  std::shared_ptr<CellBand> open_;  // the band points go into (kSpill: none)
  std::uint64_t clamped_ = 0, input_points_ = 0, records_ = 0;
};

}  // namespace asbuilt
