// What the cluster CLI tests share: simulated scans one file a station, the command lines they
// use, the single-process and the distributed archive they compare, and the ranks mpirun
// started (to kill one, or signal rank 0).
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

// `COMMAND ARCHIVE --memory 64M` and `more` (with --progress none unless `more` names one).
std::vector<std::string> Job(const std::string& command, const std::string& archive,
                             std::vector<std::string> more = {});
// The same with `--cluster local:4` first.
std::vector<std::string> Cluster(const std::string& command, const std::string& archive,
                                 std::vector<std::string> more = {});

// Every tile, meta and ledger record of the two archives equal ("" when they are, else the
// first difference).
std::string Difference(const std::string& a, const std::string& b);

// The single-process archive `dir/name`: ingest, then each command.
std::string SingleProcess(const TempDir& dir, const std::vector<std::string>& files,
                          const std::vector<std::string>& commands,
                          const std::string& name = "single");
// The archive `dir/name` ingested by `workers` workers, then each command on 4 workers.
std::string Distributed(const TempDir& dir, const std::string& name,
                        const std::vector<std::string>& files,
                        const std::vector<std::string>& commands, int workers = 4);

// The asbuilt processes mpirun started under `pid` (its ranks), by process id.
std::vector<pid_t> Ranks(pid_t pid);
// The MPI rank of process `pid` (OMPI_COMM_WORLD_RANK in its environment), -1 when unknown.
int MpiRank(pid_t pid);

}  // namespace asbuilt::testing
