// Scoring the mixed-pixel flag (`asbuilt mixed`, algorithms/mixed_pixels.hpp) against the
// simulator's truth of the cells it mixed (labels bit 29, tools/simulator/beam_model.hpp).
//
// Owns: the per-cell comparison of the archive's `mixed` layer with a labels file, scan i of the
// archive against station i of the file: counts of returns, truth-mixed cells, flagged cells and
// both, and of the cells at an object's silhouette (a 4-neighbour of another object) flagged.
// Outlier cells (bit 30) count as returns that are not mixed.
// Thread-safety: pure function (reads the archive read-only).
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "storage/status.hpp"

namespace asbuilt::testing {

struct MixedPixelScore {
  std::uint64_t returns = 0, mixed = 0, flagged = 0, flagged_mixed = 0;
  std::uint64_t edge_cells = 0, flagged_edge_cells = 0;   // beside another object's cell
  std::map<std::int32_t, std::uint64_t> false_by_object;  // flagged, not mixed: object → cells
  double precision() const { return flagged ? double(flagged_mixed) / double(flagged) : 0; }
  double recall() const { return mixed ? double(flagged_mixed) / double(mixed) : 0; }
};

// kNotFound when the archive lacks the `mixed` layer; kBadInput when the labels do not fit.
Result<MixedPixelScore> ScoreMixedPixels(const std::string& archive,
                                         const std::string& labels_file);

}  // namespace asbuilt::testing
