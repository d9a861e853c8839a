// RunStudio: `asbuilt studio`, the browser modeller's HTTP server (cpp-httplib, inside
// studio_server.cpp only): the page (tools/studio/web/, bundled at build time) and the API under
// /api/ (studio_api.hpp), until SIGINT or SIGTERM.
//
// Owns: who may call and how much, with the limits `asbuilt serve` has:
//   - loopback by default; on a loopback address a request whose Host is not this server's
//     loopback name is refused (403: another site's page reaching it through DNS rebinding);
//   - read-only unless writable; a writable studio needs a token (a browser on this machine runs
//     other sites' pages too, which may post to localhost). Every POST, PUT, PATCH or DELETE
//     under /api/ needs `Authorization: Bearer TOKEN`: none 401, a wrong one (or any on a
//     read-only studio) 403, compared in constant time;
//   - a request body over max_body_bytes is refused (413) before it is read; malformed JSON is
//     the API's 400;
//   - at most max_calls API calls in progress at once, as many more waiting for a slot (the dozen
//     tiles a page asks for at once queue); past those a call is refused 503 at once (a flood
//     is cut, not queued);
//   - a client that sends or takes nothing for stall_seconds is dropped (read/write timeouts);
//   - one answer at most budget.max_result_bytes (the API refuses larger, 413).
// Thread-safety: RunStudio blocks its caller; requests run on the server's own threads.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "engine/api/render_calls.hpp"
#include "storage/status.hpp"

namespace asbuilt::studio {

struct StudioOptions {
  std::string archive;
  std::string listen = "127.0.0.1:7412";
  bool writable = false;
  std::string token;    // required when writable
  std::string web_dir;  // the bundled page (index.html, studio.js, studio.css)
  std::uint64_t max_body_bytes = 1ull << 20;
  std::uint32_t max_calls = 8;
  std::uint32_t stall_seconds = 15;
  api::CallBudget budget;                          // of one call
  std::uint64_t job_memory_bytes = 512ull << 20;   // of one long job (detect, smooth, ...)
  std::uint64_t cells_cache_bytes = 256ull << 20;  // decoded tiles views and picks share
  std::string version;
};

// Serves until SIGINT or SIGTERM; `on_listening` gets the bound address ("127.0.0.1:PORT", the
// port chosen when 0 was asked). kInvalidArgument for a bad address, a writable studio without a
// token; kIoError when the address cannot be bound; errors opening the archive.
Status RunStudio(const StudioOptions& options,
                 const std::function<void(const std::string& address)>& on_listening);

}  // namespace asbuilt::studio
