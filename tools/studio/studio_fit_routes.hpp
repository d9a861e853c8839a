// The studio's seeded fit (seed 000 §4.3, Fig. 9): a seed rectangle of web-map pixels (or cells)
// turned into the fit job's seed_rect and fitted — at once (GET /api/fit, what `asbuilt fit
// --seed-rect ... --json` prints), or as a long job of StudioJobs whose progress carries the region
// so far (POST /api/fit, then GET /api/jobs/ID), so the page draws the region as it grows (seed
// 000 §4: the modeller watches it spread from the seed) and then the fitted surface; cancel is the
// job's. The region (algorithms/growth/region_trace.hpp, in cells) is answered as rectangles of
// the scan's web-map pixels at its pyramid's deepest zoom (RegionPixels).
// Thread-safety: as StudioApi::Handle.
#pragma once

#include <nlohmann/json_fwd.hpp>

#include "tools/studio/studio_state.hpp"

namespace asbuilt::studio {

ApiAnswer Fit(State& s, const ApiRequest& r);       // GET /api/fit
ApiAnswer StartFit(State& s, const ApiRequest& r);  // POST /api/fit

// Adds to a fit job's description (StudioJobs::Describe) with a "partial" region its
// "pixels": {"zoom", "rects": [[x0, y0, x1, y1], ...]}, one per run of the region's blocks, in
// web-map pixels of `zoom`, the scan's native zoom (runs across the azimuth seam are split).
void AddRegionPixels(State& s, nlohmann::json& job);

}  // namespace asbuilt::studio
