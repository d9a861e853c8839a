// asbuilt_api_test_server ARCHIVE [--listen A] [--writable] [--token T] [--max-calls N]
//   [--max-connections N] [--max-message BYTES] [--max-result BYTES] [--chunk BYTES]
//   [--stall SECONDS] [--memory BYTES]
// The query server with the API tests' visitor and job tables (tests/engine/api/test_visitor.hpp,
// test_job.hpp), as a process of its own, the way `asbuilt serve` runs it.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "engine/api/server.hpp"
#include "tests/engine/api/test_job.hpp"
#include "tests/engine/api/test_visitor.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s ARCHIVE [options]\n", argv[0]);
    return 1;
  }
  asbuilt::api::ServerOptions options;
  options.archive = argv[1];
  options.listen = "127.0.0.1:0";
  options.version = "test";
  for (int i = 2; i < argc; ++i) {
    const std::string flag = argv[i];
    const char* value = i + 1 < argc ? argv[i + 1] : "";
    const auto number = [&] {
      ++i;
      return std::strtoull(value, nullptr, 10);
    };
    if (flag == "--listen") {
      options.listen = value;
      ++i;
    } else if (flag == "--writable") {
      options.writable = true;
    } else if (flag == "--token") {
      options.token = value;
      ++i;
    } else if (flag == "--max-calls") {
      options.limits.max_calls_per_connection = static_cast<std::uint32_t>(number());
    } else if (flag == "--max-connections") {
      options.limits.max_connections = static_cast<std::uint32_t>(number());
    } else if (flag == "--max-message") {
      options.limits.max_message_bytes = number();
    } else if (flag == "--max-result") {
      options.limits.max_result_bytes = number();
    } else if (flag == "--chunk") {
      options.limits.stream_chunk_bytes = number();
    } else if (flag == "--stall") {
      options.limits.stream_stall_seconds = static_cast<std::uint32_t>(number());
    } else if (flag == "--memory") {
      options.memory_bytes = number();
    } else {
      std::fprintf(stderr, "unknown option %s\n", flag.c_str());
      return 1;
    }
  }
  const asbuilt::Status status =
      asbuilt::api::RunServer(options, asbuilt::testing::TestVisitors(),
                              asbuilt::testing::TestJobs(), [](const std::string& address) {
                                std::printf("listening on %s\n", address.c_str());
                                std::fflush(stdout);
                              });
  if (!status.ok()) {
    std::fprintf(stderr, "%s\n", status.ToString().c_str());
    return 3;
  }
  return 0;
}
