// The jobs of asbuilt's algorithms, in one explicit table (engine/jobs/job.hpp): what the CLI and
// the query server (`asbuilt serve` passes this table to RunServer) can run as one call. A job's
// file pair defines its entry (name, description, whether it writes, declared parameters,
// function); adding a job is one line here, and the query API lists and runs it from the entry.
// Thread-safety: an immutable table.
#pragma once

#include <span>

#include "engine/jobs/job.hpp"

namespace asbuilt {

// Every algorithm job: detect, fit.
std::span<const JobEntry> AlgorithmJobs();

}  // namespace asbuilt
