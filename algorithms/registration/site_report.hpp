// The JSON report of a site registration (site_registration.hpp) — what `--json` of a site
// command prints and what the query API would send: every pair tried (linked or why not, with
// its method, residual, overlap, iterations and warnings), every link's discrepancy before and
// after the pose graph with its χ² and whether it was rejected, the cycles' closure errors, the
// disconnected scans and the solver's summary. Angles in degrees, lengths in millimetres.
// Thread-safety: pure function.
#pragma once

#include <nlohmann/json.hpp>

#include "algorithms/registration/site_registration.hpp"

namespace asbuilt {

nlohmann::json SiteReportJson(const SiteResult& result);

}  // namespace asbuilt
