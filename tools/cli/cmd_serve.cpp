// `asbuilt serve ARCHIVE [--listen 127.0.0.1:PORT | unix:PATH] [--writable] [--token-file F]`:
// the query API (engine/api/asbuilt.capnp) for other applications, until SIGINT or SIGTERM.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "algorithms/jobs/job_table.hpp"
#include "algorithms/visitor_table.hpp"
#include "engine/api/access.hpp"
#include "engine/api/server.hpp"
#include "storage/byte_size.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/model_api.hpp"

namespace asbuilt::cli {
namespace {

struct ServeCliOptions {
  std::string archive, listen = api::kDefaultListen, token_file;
  bool writable = false;
  std::string max_result = "64M", max_message = "1M";
  std::uint32_t max_connections = 64, max_calls = 8, stall_seconds = 15;
};

Result<std::uint64_t> ByteOption(const std::string& text, const char* name) {
  auto bytes = ParseByteSize(text);
  if (!bytes.ok()) return bytes.status().WithContext(name);
  return *bytes;
}

}  // namespace

void AddServeCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<ServeCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "serve",
      "Serve an archive to other applications over Cap'n Proto RPC (engine/api/asbuilt.capnp) "
      "until SIGINT or SIGTERM",
      [options, &invocation]() -> Status {
        const ServeCliOptions& o = *options;
        api::ServerOptions server;
        server.archive = o.archive;
        server.listen = o.listen;
        server.writable = o.writable;
        if (!o.token_file.empty()) {
          ASBUILT_ASSIGN_OR_RETURN(server.token, api::ReadTokenFile(o.token_file));
        }
        ASBUILT_ASSIGN_OR_RETURN(server.limits.max_result_bytes,
                                 ByteOption(o.max_result, "--max-result"));
        ASBUILT_ASSIGN_OR_RETURN(server.limits.max_message_bytes,
                                 ByteOption(o.max_message, "--max-message"));
        server.limits.max_connections = o.max_connections;
        server.limits.max_calls_per_connection = o.max_calls;
        server.limits.stream_stall_seconds = o.stall_seconds;
        server.threads = invocation.common.EffectiveThreads();
        server.memory_bytes = invocation.common.memory_bytes;
        server.version = ASBUILT_VERSION;
        server.quiet = invocation.common.quiet;
        const std::size_t workers = api::WorkerCount(server);
        const api::ModelFunctions model = AlgorithmModelFunctions();
        return api::RunServer(
            server, AlgorithmVisitors(), AlgorithmJobs(),
            [&](const std::string& address) {
              // The first line on standard output names the address (scripts and tests read it).
              std::printf("asbuilt serve: listening on %s (%s, %zu workers)\n", address.c_str(),
                          o.writable ? "writable" : "read-only", workers);
              std::fflush(stdout);
            },
            model);
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command
      ->add_option("--listen", options->listen,
                   "HOST:PORT (port 0: any free port) or unix:PATH; loopback by default")
      ->capture_default_str();
  command->add_flag("--writable", options->writable,
                    "Allow visitor jobs (smooth, normals) through the API; a non-loopback address "
                    "then needs --token-file");
  command->add_option("--token-file", options->token_file,
                      "File holding the token writers must present (at least 16 bytes)");
  command->add_option("--max-result", options->max_result, "Largest answer of one call")
      ->capture_default_str();
  command->add_option("--max-message", options->max_message, "Largest request message")
      ->capture_default_str();
  command->add_option("--max-connections", options->max_connections, "Connections at once")
      ->capture_default_str()
      ->check(CLI::Range(1u, 100000u));
  command->add_option("--max-calls", options->max_calls, "Calls in progress per connection")
      ->capture_default_str()
      ->check(CLI::Range(1u, 1024u));
  command
      ->add_option("--stall-seconds", options->stall_seconds,
                   "End a stream whose receiver takes nothing this long")
      ->capture_default_str()
      ->check(CLI::Range(1u, 3600u));
}

}  // namespace asbuilt::cli
