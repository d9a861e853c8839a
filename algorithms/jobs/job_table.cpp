#include "algorithms/jobs/job_table.hpp"

#include "algorithms/jobs/detect_job.hpp"
#include "algorithms/jobs/fit_job.hpp"
#include "algorithms/jobs/model_auto_job.hpp"

namespace asbuilt {

std::span<const JobEntry> AlgorithmJobs() {
  // Built on first use, not at static initialisation: the entries live in other files.
  static const JobEntry kJobs[] = {
      DetectJobEntry(),
      FitJobEntry(),
      ModelAutoJobEntry(),
  };
  return kJobs;
}

}  // namespace asbuilt
