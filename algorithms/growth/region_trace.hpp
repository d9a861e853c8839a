// RegionTrace: the cells of a growing region kept as a coarse mask and written compactly, for a
// display that draws the region as it grows (the studio's live fit, seed 000 §4: the modeller
// watches the region spread from the seed rectangle).
//
// Owns: the mask — blocks of `block` × `block` cells, one byte each, a block set where any cell
// of the region lies in it; the block is the least that keeps the mask within 1024 blocks a side
// (a 14336-column scan: 14-cell blocks) — its update from GrowthSteps (growth_observer.hpp; a
// restart clears it) and its JSON: {"type", "points", "final", "block", "columns", "rows",
// "runs": [[v, u0, u1, u0, u1, ...], ...]} — per block row v that holds any, the half-open block
// column ranges [u0, u1) set, so a pipe's strip is a few numbers a row. A cell (u, v) is in block
// (u / block, v / block).
// Memory: one byte per block (at most 1024 × 1024).
// Thread-safety: one thread at a time.
#pragma once

#include <cstdint>
#include <nlohmann/json_fwd.hpp>
#include <vector>

#include "algorithms/growth/growth_observer.hpp"

namespace asbuilt {

class RegionTrace {
 public:
  // For a grid of `columns` × `rows` cells.
  RegionTrace(std::uint32_t columns, std::uint32_t rows);

  // The step's cells set (after clearing the mask for a restart); cells outside the grid are
  // counted in `outside` and left out.
  void Apply(const GrowthStep& step);
  nlohmann::json Json() const;

  std::uint32_t block() const { return block_; }
  std::uint64_t outside() const { return outside_; }

 private:
  std::uint32_t columns_ = 0, rows_ = 0, block_ = 1, block_cols_ = 0, block_rows_ = 0;
  std::vector<std::uint8_t> mask_;
  std::uint32_t row_lo_ = UINT32_MAX, row_hi_ = 0;  // block rows set: [lo, hi]
  PrimitiveType type_ = PrimitiveType::kPlane;
  std::uint64_t points_ = 0, outside_ = 0;
  bool final_ = false;
};

}  // namespace asbuilt
