// `--cluster SPEC` for the commands that run jobs over an archive's scans (the visitor commands,
// `detect`; `ingest` shares the local launch): local:N starts the same command line as N MPI
// ranks on this machine (tools/cluster/local_launch.hpp), mpi runs this process's share of the
// job mpirun started (tools/cluster/cluster_job.hpp), with SIGINT and SIGTERM as cancel. The
// same work also runs in one process over an archive whose shards are not merged yet, store by
// store (engine/archive/sharded_job.hpp), so a command never sees only the base.
// Owns: that glue, and the closing line a cluster job prints.
// Thread-safety: main thread only.
#pragma once

#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tools/cli/command.hpp"
#include "tools/cluster/cluster_job.hpp"
#include "tools/cluster/cluster_spec.hpp"

namespace asbuilt::cli {

// local:N: runs the invocation's command line under mpirun and sets its exit code; reports a
// non-zero one (what the workers committed stays; the same command resumes).
Status LaunchLocalCluster(std::uint32_t workers, Invocation& invocation);

// The reports rank 0 (or the one process) collected, each store's in plan order.
using ClusterFinish = std::function<Status(const std::vector<std::string>& reports)>;

// `spec_text` as --cluster names it: the job across workers; rank 0 then calls `finish` and
// prints the closing line (workers, seconds, bytes MPI moved) on `closing`, unless quiet.
Status RunClusterCommand(const std::string& spec_text, Invocation& invocation,
                         cluster::ClusterJob job, const ClusterFinish& finish,
                         std::FILE* closing = stdout);

// Whether `archive` has shards not merged yet (a catalogue); errors reading it are returned.
Result<bool> HasShards(const std::string& archive);

// One process: `job.work` over every store of the plan with one worker, SIGINT as cancel, then
// `finish`.
Status RunOverShards(const cluster::ClusterJob& job, const ClusterFinish& finish);

}  // namespace asbuilt::cli
