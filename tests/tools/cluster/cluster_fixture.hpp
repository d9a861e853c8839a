// What the cluster CLI tests share: simulated scans one file a station, the ingest command line
// they use, and the ranks mpirun started (to kill one, or signal rank 0).
// Thread-safety: test helpers, the test's thread.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

#include "tests/support/temp_dir.hpp"

namespace asbuilt::testing {

// `asbuilt simulate` of `stations` pipe-rack stations, split into one PTX file a station.
std::vector<std::string> SimulatedScans(const TempDir& dir, int stations, const std::string& grid);

// `ingest ARCHIVE FILES --tile 32 --memory 64M --progress none` and `more`.
std::vector<std::string> IngestArgs(const std::string& archive,
                                    const std::vector<std::string>& files,
                                    std::vector<std::string> more = {});

// The asbuilt processes mpirun started under `pid` (its ranks), by process id.
std::vector<pid_t> Ranks(pid_t pid);
// The MPI rank of process `pid` (OMPI_COMM_WORLD_RANK in its environment), -1 when unknown.
int MpiRank(pid_t pid);

}  // namespace asbuilt::testing
