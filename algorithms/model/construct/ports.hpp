// The ports of a feature (seed 000 §5.3.3: connected parts share their ports exactly) — where a
// part's axis ends, which way it leaves, the diameter there — derived from its parameters.
//
// Owns: FeaturePorts for every feature type, and the test of two ports meeting.
// Thread-safety: pure functions.
#pragma once

#include <vector>

#include "storage/feature.hpp"

namespace asbuilt {

// Pipe: start (outward start − end), end. Elbow: start, end. Tee: run start, run end, branch
// end. Reducer: start, end. Cap: its base. Flange: the face and, unless blind, the pipe side
// (at the hub's end for a weld-neck). Steel, ball, prism, box and Boolean: none.
std::vector<Port> FeaturePorts(const Feature& feature);

// Two ports meet when their points coincide within `distance`, they face each other (outward
// directions opposite within `angle_radians`) and their diameters agree within `distance`.
bool PortsMeet(const Port& a, const Port& b, double distance, double angle_radians);

}  // namespace asbuilt
