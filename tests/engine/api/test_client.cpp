// asbuilt_api_test_client ADDRESS SCAN SLOW_MS: streams the decoded point tiles of SCAN from a
// server through the client library, taking SLOW_MS per tile, and prints "streaming tiles" once
// the first has arrived — the slow consumer the API tests kill in the middle of a stream.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

#include "engine/api/client.hpp"

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s ADDRESS SCAN SLOW_MS\n", argv[0]);
    return 1;
  }
  const int slow_ms = std::atoi(argv[3]);
  try {
    asbuilt::client::Client client(argv[1]);
    asbuilt::client::TileQuery query;
    query.scan = argv[2];
    std::uint64_t tiles = 0;
    client.Tiles(query, [&](asbuilt::client::Tile&&) {
      if (tiles++ == 0) {
        std::printf("streaming tiles\n");
        std::fflush(stdout);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(slow_ms));
    });
    std::printf("%llu tiles\n", static_cast<unsigned long long>(tiles));
  } catch (const asbuilt::client::Error& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  }
  return 0;
}
