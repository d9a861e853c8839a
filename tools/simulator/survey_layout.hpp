// The survey a surveyor designs for a free-standing object (`simulate --layout survey`, issue 21):
// stations round it and sphere targets on poles between neighbouring stations, so that every
// pair of neighbours registers by targets they both see, whatever the object's own geometry
// offers. Why: stations round a convex object seen only from outside (the monument's four-fold
// stepped pyramid) share its faces one side at a time and the featureless ground; no pair fixes
// the offset along a face, and no loop of such pairs fixes the object's width and depth
// (bench/results/2026-12-25-site-registration.md). Surveyors set targets for this.
//
// Owns: the design. Stations: PlaceStationsAround's circle (N at 360°/N, ≤ 45° apart for N ≥ 8).
// Targets: three spheres in each gap between neighbouring stations, about the chord's midpoint
// (so within about half the station spacing of both) and across the chord (none behind another
// as the neighbours see them), on thin poles, at heights and offsets that differ from gap to gap —
// no two gaps' triangles alike (a station sees two gaps: a match of one onto the other would
// otherwise fit as well) and no three targets level (a level triangle fits its mirror image too).
// The spheres are `sphere target` objects, the poles `pole`. Thread-safety: pure functions.
#pragma once

#include <vector>

#include "storage/status.hpp"
#include "tools/simulator/scene.hpp"

namespace asbuilt::sim {

struct SurveyOptions {
  double margin_m = 6.0;  // the station circle: PlaceStationsAround's margin
  // The spheres': sized for the benches' 720 × 360 grid (0.5°, 9.6 cm apart at 11 m, the gap's
  // middle), where a 0.4 m sphere gets about as many points as a 145 mm one does from a real
  // scanner's 6 mm at 10 m.
  double target_radius_m = 0.4;
  double pole_radius_m = 0.02;
};

// N ≥ 3 stations round `scene`'s bounded objects, and their targets added to `scene` (its
// objects prepared); kInvalidArgument for N < 3 or a scene with no bounded object.
Result<std::vector<Station>> PlanSurvey(Scene& scene, int count, const ScannerSettings& settings,
                                        const SurveyOptions& options = {});

}  // namespace asbuilt::sim
