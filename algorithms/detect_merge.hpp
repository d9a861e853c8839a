// Step 3 of detection (algorithms/detect.hpp): the strips' pieces merged into primitives, and
// the strips' labels deduplicated into one label per point.
//
// Owns: which pieces are one surface — compatible parameters and near boxes, a piece lying on a
// larger one of another type, and pieces of two strips that label the same points of a halo
// tile (a region grown on past its strip's border into its neighbour's columns, where the
// neighbour grew it too) — the joint refit and snap of each primitive, and the label of a point
// two strips labelled: its own strip's (the strip whose columns hold its tile), else the first
// other strip's, in strip order. So the result depends on the strips' results only, never on
// which strip finished first. Points, pieces and ranks are counted after the deduplication: a
// piece whose points all went to another strip's is left out of its primitive, and a primitive
// left with fewer than min_points points is dropped (its points unlabelled).
// Memory: the pieces (with their samples), two strips' labels of one tile unpacked at a time,
// and the result's packed labels.
// Thread-safety: one call at a time per set of strips.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/detect.hpp"
#include "algorithms/detect_strip.hpp"

namespace asbuilt {

// Merges the pieces of `strips` (strips[k] grown over ranges[k]; `tile_cols` the grid's tile
// columns) into result.primitives and result.labels, and counts result.stats.points_labelled.
// The strips' pieces and labels are used up. kInternal if a strip's labels do not unpack.
Status MergeStrips(const DetectOptions& options, std::span<const StripRange> ranges,
                   std::uint32_t tile_cols, std::vector<StripResult>& strips, DetectResult& result);

}  // namespace asbuilt
