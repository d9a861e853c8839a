// RunLocalCluster: `--cluster local:N` — the same command started as N ranks of an MPI job on
// this machine by OpenMPI's own launcher (`mpirun --oversubscribe -n N asbuilt ... --cluster
// mpi`), so trials and tests run exactly what a user's cluster runs.
// SIGTERM to this process is forwarded to mpirun, SIGINT reaches it from the terminal: either
// cancels every rank (tools/cluster/cluster_job.hpp).
// Thread-safety: blocks the calling thread until the job ends.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt::cluster {

// `arguments`: the command line after the program name; its `--cluster` value is replaced by
// `mpi`, and `--threads` (when absent) set to this machine's cores over `workers`, at least 1.
// Returns mpirun's exit code (non-zero when any rank failed or died). kNotFound when mpirun is
// not installed (Debian: openmpi-bin).
Result<int> RunLocalCluster(std::uint32_t workers, std::vector<std::string> arguments);

// The arguments of one rank, as RunLocalCluster passes them (exposed for tests).
std::vector<std::string> RankArguments(std::uint32_t workers, std::vector<std::string> arguments,
                                       unsigned cores);

}  // namespace asbuilt::cluster
