// ClusterSpec: what `--cluster SPEC` names (issue 24): `local:N` (N MPI workers started on this
// machine by mpirun, for trials and tests) or `mpi` (this process is one rank of a job a user
// started with their cluster's `mpirun`).
// Thread-safety: pure functions and value types.
#pragma once

#include <cstdint>
#include <string>

#include "storage/status.hpp"

namespace asbuilt::cluster {

struct ClusterSpec {
  enum class Kind : std::uint8_t { kLocal, kMpi };
  Kind kind = Kind::kMpi;
  std::uint32_t workers = 0;  // kLocal: how many; kMpi: the job's size decides
};

// kInvalidArgument naming the spec and what is accepted.
Result<ClusterSpec> ParseClusterSpec(const std::string& text);

}  // namespace asbuilt::cluster
