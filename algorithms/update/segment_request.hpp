// SegmentSector: stage 5 of the solid update (seed 001 §4.5) as one request — the seeds a user
// gives (grid cells of a scan: a pixel or a box; or every connected set of |K| over a threshold)
// and the method (the discrete contour from those seeds, or the threshold baseline) — shared by
// `asbuilt segment` and `asbuilt update-solid`.
//
// Owns: turning seeds into vertex sets of the sector and the errors of seeds that name nothing.
// Thread-safety: pure function.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "algorithms/update/discrete_contour.hpp"

namespace asbuilt {

enum class SegmentMethod : std::uint8_t { kContour, kThreshold };

struct SegmentRequest {
  SegmentMethod method = SegmentMethod::kContour;
  std::uint32_t seed_scan = 0;          // the scan whose grid the seed cells are of
  std::vector<CellRect> seed_cells;     // one contour from each (a pixel is a 1 × 1 rectangle)
  std::vector<std::string> seed_names;  // per seed, for messages ("--seed-pixel 12,40")
  // A contour from every connected set of |K| > seed_threshold of one sign (ThresholdComponents).
  std::optional<double> seed_threshold;
  // The baseline's cut (kThreshold) and the size under which a component is dropped (counted).
  double threshold = 0;
  std::uint32_t min_vertices = 20;
  ContourParams contour;  // resolved against the sector by SegmentSector
};

// The cut the baseline uses when none is given: where the contour's external force is half,
// f_ex = 0.5, i.e. |K| = (0.14/0.86)^(1/α) · band (0.546 band at the seed's α = 3).
double DefaultThreshold(const ContourParams& params);

// The segmentation of `sector` as `request` asks; threshold components under `min_vertices` are
// counted in Segmentation::dropped_components (seeds or baseline regions alike). kBadInput naming
// the seed whose cells hold no mesh vertex of the sector, or the threshold no component of
// `min_vertices` reaches; kInvalidArgument when the contour is asked for with no seed.
Result<Segmentation> SegmentSector(const SectorMesh& sector, const SegmentRequest& request);

}  // namespace asbuilt
