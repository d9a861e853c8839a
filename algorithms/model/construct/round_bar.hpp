// Whether a detected thin cylinder is a solid round steel bar (JIS G 3191) rather than a pipe:
// the automatic modelling's rule, asked of every cylinder before it is snapped to a pipe size.
//
// Owns: the rule. A cylinder is a bar when its fitted diameter is nearest a catalogue round bar
// (`SectionShape::kRound`) and every pipe outside diameter (ASME B36.10M, JIS G 3452) is farther
// by more than `margin` (a 36 mm bar: the nearest pipes are 34.0 and 42.2 mm). Where a pipe's
// diameter is as near (a 60 mm bar and 60.3/60.5 mm pipes, 90 against 88.9/89.1, 42 against
// 42.2: apart by less than a thin cylinder's fit error), the diameter cannot tell, and the data
// can only at an end: a bar's end is a solid face across its axis, a pipe's a ring of its wall
// with the bore inside. So the cylinder is a bar there only when `min_core_points` points lie on
// the plane across an end (within `face_window` of it along the axis) within `core_fraction` of
// the radius of the axis; else it stays a pipe (a pipe's bore is seen only at an open end, and a
// pipe is what a run of cylinders on a rack mostly is).
// Complexity: O(catalogue) plus, when ambiguous, one point query per end.
// Thread-safety: pure function (the point query's own).
#pragma once

#include <cstddef>
#include <optional>

#include "algorithms/model/construct/model_input.hpp"
#include "algorithms/standards.hpp"
#include "storage/feature.hpp"

namespace asbuilt {

struct RoundBarOptions {
  double tolerance = 0.003;    // metres between the fitted diameter and the bar's (as for pipes)
  double margin = 0.001;       // metres a pipe's diameter must be farther than the bar's
  double face_window = 0.006;  // metres either side of an end along the axis: its face
  double core_fraction = 0.6;  // of the radius: an end face's points this near the axis
  std::size_t min_core_points = 8;
};

// The round bar `cylinder` is (the header's rule), or nullopt: a pipe or neither. `points` may be
// empty (then an ambiguous diameter is a pipe's).
std::optional<SteelSection> RoundBarOf(const ModelInputPrimitive& cylinder,
                                       const StandardsCatalogue& catalogue,
                                       const RoundBarOptions& options, const PointsInBox& points);

// The steel feature of the bar: a round-bar section of the catalogue diameter along the
// cylinder's axis over its points' axial extent, with the cylinder as its source.
Feature RoundBarFeature(const ModelInputPrimitive& cylinder, const SteelSection& bar);

}  // namespace asbuilt
