// BinnedSink: the sink of unstructured clouds (PLY, PCD, XYZ, LAS, E57 scans without a lattice),
// which bins every point into the cell of an angular grid (index/angular_grid.hpp) around the
// scan's origin that its direction names, computed exactly as DirectionOf and AngularGrid::CellOf
// would (fast_direction.hpp).
//
// Owns: the grid's cells and how they are held — the whole grid in one band when it fits the
// budget (half of --memory, less what the reader holds; 32 bytes a cell and 48 a point, the most
// a point can cost when it is stacked, each plus the scan's attribute record), the points offered
// straight into it from every thread at once (one-byte cell locks); otherwise spill groups of
// whole tile-column bands (spill_groups.hpp; records of 37 bytes plus the attribute record,
// grouped in the parallel stage, written in the serial one) — and the emit, group by group (a
// group's spill file placed in parallel), a tile column at a time. Every point is kept: the
// nearest of a cell is its lattice point, the others are stacked behind it nearest first
// (CellBand; at equal distance by the point data), so the archive is the same at any thread
// count, chunk size or budget.
// Memory: 32 bytes a cell, plus 48 per stacked point of the group being placed (each plus the
// attribute record); spill groups are sized for the points spread over the columns as in the
// whole cloud (a group far denser than the average holds more).
// Thread-safety: as PassStages; Plan and Emit from one thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "engine/ingest/pipeline/band_sink.hpp"
#include "engine/ingest/pipeline/cloud_frame.hpp"
#include "engine/ingest/pipeline/fast_direction.hpp"
#include "engine/ingest/pipeline/spill_groups.hpp"
#include "index/angular_grid.hpp"

namespace asbuilt {

struct BinnedLayout {
  float intensity_scale = 1.0f;
  std::uint64_t budget = 0;        // bytes of cells held at once
  std::uint64_t memory_bytes = 0;  // --memory (the spill files' buffers)
  std::string spill_dir;
  std::uint64_t data_offset = 0, data_bytes = 0;  // the reader's (ByteProgress)
  std::uint64_t points = 0;  // points the pass offers (counted by the first pass)
};

class BinnedSink final : public BandSink {
 public:
  // `scan` carries the grid's columns and rows and the rest but the statistics.
  BinnedSink(const BandSinkSettings& settings, ScanInfo scan, const AngularGrid& grid,
             const BinnedLayout& layout, const CloudFrame& frame, ScanWriter& writer,
             tbb::task_arena& arena, const std::atomic<bool>* cancel, ProgressReporter* reporter);

  // Sizes the groups (one: the whole grid in memory) and opens the spill files when there are
  // several. kInvalidArgument when a band or the groups need more than the budget allows.
  Status Plan();
  Status Decode(PointBatch& batch) override;
  Status Place(PointBatch& batch, std::vector<BandUnit>& closed) override;
  // After the pass: every group placed, cut, encoded and committed (the last publishes the scan).
  Status Emit();

  std::uint64_t clamped_intensity() const { return clamped_.load(); }

 private:
  // The records and what was not stored of them.
  void Complete(ScanInfo& scan) override;
  // The cells of a spilled batch, as records grouped by spill group.
  void GroupRecords(PointBatch& batch, std::uint64_t& clamped) const;

  const AngularGrid grid_;
  const FastCells cells_;
  const BinnedLayout layout_;
  const CloudFrame frame_;
  ByteProgress bytes_;
  std::optional<SpillGroups> spill_;  // several groups
  std::shared_ptr<CellBand> whole_;   // one group: the whole grid
  std::atomic<std::uint64_t> clamped_{0};
  // The second pass's records: all, not points, at the origin (no direction to bin them by).
  std::atomic<std::uint64_t> records_{0}, invalid_{0}, at_origin_{0};
};

}  // namespace asbuilt
