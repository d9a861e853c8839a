// NominalAngles: the nominal angles of a lattice scan — azimuth per column, zenith per row — from
// its points (seed 000 §3.2: θ = atan2(y, x), φ = acos(z / r)), shared by the PTX, organized PCD
// and indexed E57 paths.
//
// Owns: the estimate: per column the azimuth of its lowest sampled row's point, summed into the
// sweep from column to column; a least-squares line of zenith over rows, from every 8th row
// (cheap, and plenty for thousands of samples). Points may come in any order: a column's azimuth
// is held until Fold() takes the columns before a given one in order (streaming column bands fold
// each band as it closes; any other order folds all at the end), so the estimate depends only on
// the points, and the zenith sums on their order (the order of the file). The folded state is an
// AngleEstimate, which the ingest ledger saves so that a PTX ingest resumed at a band boundary ends
// with the same estimate.
// Thread-safety: one thread at a time (a pipeline's serial stage).
#pragma once

#include <cstdint>
#include <limits>
#include <vector>

#include "storage/archive_meta.hpp"

namespace asbuilt {

// The folded estimate (the ledger saves it).
struct AngleEstimate {
  double first_column = -1, last_column = -1, first_azimuth = 0, last_azimuth = 0, sweep = 0;
  double n = 0, sum_row = 0, sum_zenith = 0, sum_row2 = 0, sum_row_zenith = 0;
};

class NominalAngles {
 public:
  // `folded` restores a resumed scan whose columns before `next_column` are folded.
  // `enabled` false: no estimate (the scan keeps its default angles).
  explicit NominalAngles(std::uint32_t next_column = 0, const AngleEstimate& folded = {},
                         bool enabled = true);

  static constexpr std::uint32_t kRowSampling = 8;

  // The point (quantised scanner-frame coordinates) of cell (column, row); only every 8th row
  // counts. REQUIRES: column >= the columns folded so far.
  void Add(std::uint32_t column, std::uint32_t row, const std::int64_t* q) {
    if (enabled_ && row % kRowSampling == 0) Sample(column, row, q);
  }
  // Folds the columns before `end_column` into the estimate, in column order.
  void Fold(std::uint32_t end_column);
  const AngleEstimate& folded() const { return estimate_; }
  // Sets the scan's azimuth start and step (and whether it wraps) and zenith start and step from
  // the estimate. REQUIRES: every column folded.
  void Finish(ScanInfo& scan) const;

 private:
  static constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  struct ColumnSample {  // a column's lowest sampled row and its point's azimuth
    std::uint32_t row = kNone;
    double azimuth = 0;
  };
  void Sample(std::uint32_t column, std::uint32_t row, const std::int64_t* q);

  bool enabled_;
  std::uint32_t folded_;               // columns before it are folded
  std::vector<ColumnSample> pending_;  // column folded_ + i at i, grown as columns come
  AngleEstimate estimate_;
};

}  // namespace asbuilt
