// `asbuilt studio ARCHIVE [--listen 127.0.0.1:PORT] [--writable --token-file F]`: the browser
// modeller (tools/studio/): the page and its HTTP API over the archive, until SIGINT or SIGTERM.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "engine/api/access.hpp"
#include "storage/byte_size.hpp"
#include "tools/cli/commands.hpp"
#include "tools/studio/studio_server.hpp"

namespace asbuilt::cli {
namespace {

struct StudioCliOptions {
  std::string archive, listen = "127.0.0.1:7412", token_file, web_dir = ASBUILT_STUDIO_WEB_DIR;
  bool writable = false;
  std::string max_result = "64M", max_body = "1M";
  std::uint32_t max_calls = 8, stall_seconds = 15;
};

Result<std::uint64_t> ByteOption(const std::string& text, const char* name) {
  auto bytes = ParseByteSize(text);
  if (!bytes.ok()) return bytes.status().WithContext(name);
  return *bytes;
}

}  // namespace

void AddStudioCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<StudioCliOptions>();
  CLI::App* command = AddCommand(
      app, invocation, "studio",
      "The browser modeller: a web page and its HTTP API over the archive (open the address it "
      "prints), until SIGINT or SIGTERM",
      [options, &invocation]() -> Status {
        const StudioCliOptions& o = *options;
        studio::StudioOptions studio;
        studio.archive = o.archive;
        studio.listen = o.listen;
        studio.writable = o.writable;
        studio.web_dir = o.web_dir;
        if (!o.token_file.empty()) {
          ASBUILT_ASSIGN_OR_RETURN(studio.token, api::ReadTokenFile(o.token_file));
        }
        ASBUILT_ASSIGN_OR_RETURN(studio.budget.max_result_bytes,
                                 ByteOption(o.max_result, "--max-result"));
        ASBUILT_ASSIGN_OR_RETURN(studio.max_body_bytes, ByteOption(o.max_body, "--max-body"));
        studio.max_calls = o.max_calls;
        studio.stall_seconds = o.stall_seconds;
        studio.budget.threads = invocation.common.EffectiveThreads();
        // Each call in progress renders within its share of the budget.
        studio.budget.memory_bytes =
            std::max<std::uint64_t>(invocation.common.memory_bytes / o.max_calls, 32ull << 20);
        // A long job takes half of it, as `asbuilt serve`'s jobs that write do.
        studio.job_memory_bytes =
            std::max<std::uint64_t>(invocation.common.memory_bytes / 2, 64ull << 20);
        // The decoded tiles views and picks share: half of it too (a view of 800 x 600 at 60°
        // on 100 M points reads ~45 MiB of cells; the reflectance of the whole scan is 400).
        studio.cells_cache_bytes = invocation.common.memory_bytes / 2;
        studio.version = ASBUILT_VERSION;
        return studio::RunStudio(studio, [&](const std::string& address) {
          // The first line on standard output names the address (scripts and tests read it).
          std::printf("asbuilt studio: listening on %s (%s): open http://%s/%s\n", address.c_str(),
                      o.writable ? "writable" : "read-only", address.c_str(),
                      o.writable ? "#token=TOKEN (the token of --token-file)" : "");
          std::fflush(stdout);
        });
      });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_option("--listen", options->listen, "HOST:PORT (port 0: any free port); loopback")
      ->capture_default_str();
  command->add_flag("--writable", options->writable,
                    "Allow edits of the feature model from the page (needs --token-file)");
  command->add_option("--token-file", options->token_file,
                      "File holding the token writes must present (at least 16 bytes)");
  command->add_option("--web-dir", options->web_dir, "The bundled page to serve")
      ->capture_default_str();
  command->add_option("--max-result", options->max_result, "Largest answer of one call")
      ->capture_default_str();
  command->add_option("--max-body", options->max_body, "Largest request body")
      ->capture_default_str();
  command->add_option("--max-calls", options->max_calls, "API calls in progress at once")
      ->capture_default_str()
      ->check(CLI::Range(1u, 1024u));
  command
      ->add_option("--stall-seconds", options->stall_seconds,
                   "Drop a client that sends or takes nothing this long")
      ->capture_default_str()
      ->check(CLI::Range(1u, 3600u));
}

}  // namespace asbuilt::cli
