// RunMpiIngest: `asbuilt ingest ... --cluster mpi` on each rank of an MPI job (issue 24). MPI
// only places partitions and collects results; the plan and the ingest of a shard are the
// library's (engine/ingest/sharded_ingest.hpp).
//
// Owns: the job's steps and who does what: rank 0 prepares the base archive and looks for the
// plan of an earlier run; without one every rank counts the scans of its own files, the counts
// are summed on every rank and rank 0 writes the plan into the catalogue; then every rank ingests
// its shard, and rank 0 prints every rank's report in rank order. After each step all ranks
// agree whether to go on: the first failure (naming its worker) ends the job on rank 0 with
// that failure's status, the other ranks end quietly.
// Thread-safety: the calling thread, once per process.
#pragma once

#include <atomic>
#include <functional>
#include <string>

#include "engine/ingest/ingest.hpp"
#include "tools/cluster/mpi_session.hpp"

namespace asbuilt::cluster {

// `describe`: the text an ingest report prints as (the CLI's); `quiet`: no closing line;
// `finish_shard` (when given): run by each rank on its shard's directory once its ingest is
// committed — the CLI stores the shard's scans' overviews there, so the studio answers an
// unmerged archive's first screen as a merged one's (a failure is the rank's). Rank 0 returns
// the job's status, the others kOk (their failures reach rank 0).
Status RunMpiIngest(const MpiSession& session, const IngestOptions& options,
                    const std::atomic<bool>* cancel,
                    const std::function<std::string(const IngestReport&)>& describe, bool quiet,
                    const std::function<Status(const std::string& shard)>& finish_shard = {});

}  // namespace asbuilt::cluster
