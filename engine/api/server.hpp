// RunServer: `asbuilt serve ARCHIVE` — the query API (engine/api/asbuilt.capnp) over Cap'n Proto
// RPC, on TCP or a unix socket, until SIGINT or SIGTERM.
//
// Owns: the listening socket, the connections (each its own RPC system with the limits below),
// the worker threads calls run on, visitor jobs and jobs, and a clean stop. Every call reads one
// LMDB snapshot (engine/api/README.md). The visitors and jobs the server can run are given by the
// caller (the tools layer passes algorithms' tables), so this library does not depend on
// algorithms; jobs that write, like visitors, run for writers only.
// Limits against hostile or broken clients: a message over max_message_bytes, past the nesting
// limit, or not Cap'n Proto ends its connection (counted in ServerStats.connectionsAborted); a
// call past max_calls_per_connection or a connection past max_connections is refused as
// `overloaded`; an answer over max_result_bytes fails as `tooLarge`; a stream whose receiver
// accepts nothing for stream_stall_seconds is ended (it would pin its snapshot). Other
// connections are served meanwhile.
// Memory: calls in progress at once are at most `workers` (each answer ≤ max_result_bytes, held
// once as engine data and once as a message) plus two stream chunks per stream; `workers`
// follows from --memory (see ServerOptions).
// Thread-safety: RunServer blocks the calling thread (the event loop); call it from the main
// thread of a process that has not started other threads yet (signals are captured for all
// threads that the server starts).
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>

#include "engine/api/model_functions.hpp"
#include "engine/jobs/job.hpp"
#include "engine/visit/visitor_registry.hpp"
#include "storage/status.hpp"

namespace asbuilt::api {

struct ServerLimits {
  std::uint64_t max_message_bytes = 1ull << 20;  // requests are small
  std::uint32_t nesting_limit = 16;
  std::uint64_t max_result_bytes = 64ull << 20;
  std::uint32_t max_calls_per_connection = 8;
  std::uint32_t max_connections = 64;
  std::uint64_t stream_chunk_bytes = 1ull << 20;
  std::uint32_t stream_stall_seconds = 15;
};

struct ServerOptions {
  std::string archive;
  std::string listen = "127.0.0.1:7411";  // HOST:PORT (port 0: any free port) or unix:PATH
  bool writable = false;
  std::string token;  // empty: none (refused for a writable server on a non-local address)
  ServerLimits limits;
  unsigned threads = 2;  // per call that renders (TBB)
  std::uint64_t memory_bytes =
      1ull << 30;       // workers = memory / (2 · max_result), in [2, min(32, cores)]
  std::string version;  // reported to clients
  bool quiet = false;   // no log lines on stderr
};

// Called once when the server is listening, with the address clients should use (the actual
// port when 0 was asked).
using ServerReady = std::function<void(const std::string& address)>;

// Serves until SIGINT or SIGTERM, then stops accepting, cancels streams and jobs (their finished
// work is committed), joins its threads and returns Ok. kInvalidArgument for a bad address, a
// writable non-local server without a token, or limits out of range; kNotFound for a missing
// archive; kIoError when the address cannot be bound. `model`: how the feature model's calls make
// their documents and meshes (engine/api/model_functions.hpp); without it they are unsupported.
Status RunServer(const ServerOptions& options, std::span<const VisitorEntry> visitors,
                 std::span<const JobEntry> jobs, const ServerReady& ready,
                 const ModelFunctions& model = {});

// The number of worker threads a server with these options runs.
std::size_t WorkerCount(const ServerOptions& options);

}  // namespace asbuilt::api
