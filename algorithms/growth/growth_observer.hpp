// GrowthObserver: who watches a region grow (the studio draws a seeded fit's region as it grows,
// seed 000 §4: the modeller sees the region spread from the seed rectangle).
//
// Owns: what the grower tells (GrowthStep: the cells of the members added since the last step,
// or of the whole region where what was shown before no longer holds) and how often (every
// `every` members added, and where the region starts, rolls back, ends growing and is final).
// Why cells and not points: a display draws cells of the scan image; the neighbourhood knows each
// point's cell (GrowthNeighbourhood::CellOf) and the grower asks it only while somebody listens.
// Without an observer the grower does one null test per member expanded, and nothing else.
// Thread-safety: called on the growing thread.
#pragma once

#include <cstdint>
#include <functional>
#include <span>

#include "algorithms/primitive.hpp"
#include "index/tile_grid.hpp"

namespace asbuilt {

struct GrowthStep {
  PrimitiveType type = PrimitiveType::kPlane;  // of the region growing (auto tries several)
  // The cells of the members added since the last step; with `restart`, of the whole region (the
  // region shown so far is void: another type's trial, a roll-back after drift, the final region).
  std::span<const CellCoord> cells;
  bool restart = false;
  bool final = false;         // the region the fit returns (after every trial and the snap)
  std::uint64_t members = 0;  // the region's size after this step
};

struct GrowthObserver {
  std::uint64_t every = 2048;  // members added between steps (at least 1)
  bool cells = true;           // false: steps carry no cells (one that only polls a cancel)
  // Told each step; false stops the growth, which then ends kCancelled (a cancelled fit).
  std::function<bool(const GrowthStep& step)> grown;
};

}  // namespace asbuilt
