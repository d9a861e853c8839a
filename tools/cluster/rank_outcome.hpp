// RankOutcome: one rank's status and report as the text MPI carries to rank 0 (issue 24).
// Owns: the form — the status code, its message on one line, then the rest (a report) — and the
// choice of the job's status from every rank's: the first failure, named by its worker.
// Thread-safety: pure functions.
#pragma once

#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt::cluster {

struct RankOutcome {
  Status status;
  std::string rest;
};

std::string EncodeOutcome(const Status& status, const std::string& rest = {});
RankOutcome DecodeOutcome(const std::string& text);

// The first failure of `outcomes` (in rank order) as "worker R: message"; with `prefer_real`,
// a failure other than kCancelled comes before any cancellation (the ranks a failure stopped
// report kCancelled). Ok when every rank succeeded.
Status FirstFailure(const std::vector<RankOutcome>& outcomes, bool prefer_real = false);

}  // namespace asbuilt::cluster
