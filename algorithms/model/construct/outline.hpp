// The outline of a feature as world-frame polylines, for drawing a model over a scan's image
// (seed 000 Fig 2b: the modelled parts over the Mercator image).
//
// Owns: per type, the lines a viewer recognises the part by — a pipe's end circles and four
// generators, an elbow's end circles and its centre and outer arcs, a flange's two rims, a tee's
// run and branch, a reducer's ends and generators, a section's end profiles and edges, a ball's
// three great circles, a prism's and a box's edges. Circles have `segments` sides.
// Thread-safety: pure functions.
#pragma once

#include <vector>

#include "storage/feature.hpp"

namespace asbuilt {

std::vector<std::vector<Vec3>> FeatureOutline(const Feature& feature, int segments = 24);

}  // namespace asbuilt
