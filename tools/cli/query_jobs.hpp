// The job calls of `asbuilt query ADDRESS`: `visitors` and `jobs` (what the server can run, with
// each parameter's declaration), and `run NAME [--scan S] [--param K=V]... [-o FILE|-]` — a
// visitor job or a job of the server's table, with progress; jobs that write go through a
// writer (`--token-file`), jobs that only read run on any server.
// Owns: those subcommands and how their answers print.
// Thread-safety: main thread only.
#pragma once

#include <functional>
#include <memory>

#include "engine/api/client.hpp"
#include "tools/cli/command.hpp"

namespace asbuilt::cli {

using QueryCall = std::function<Status(client::Client&)>;

// Adds the subcommands to `query`; the one chosen stores its call in `*action`.
void AddQueryJobCalls(CLI::App& query, const Invocation& invocation,
                      const std::shared_ptr<QueryCall>& action);

}  // namespace asbuilt::cli
