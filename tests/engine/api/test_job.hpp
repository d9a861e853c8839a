// The job table the API tests' server runs: the server takes its jobs from its caller (the CLI
// passes algorithms' detect and fit), so the engine's tests give it jobs of their own.
// "count_tiles" only reads: it walks every tile of the chosen scans' points layer (taking
// `delay_ms` per tile, with progress), and returns {"scans": [{"scan", "tiles", "points"}]}.
// "copy_layer" writes: it runs the test visitor copy_intensity (`scale`) over the chosen scans
// through the scheduler, and returns {"scans": [{"scan", "tiles_visited"}]}.
// Thread-safety: an immutable table.
#pragma once

#include <span>

#include "engine/jobs/job.hpp"

namespace asbuilt::testing {

std::span<const JobEntry> TestJobs();

}  // namespace asbuilt::testing
