// What the query-API tests share: a small archive with known content (two PTX scans, one
// coloured and posed, plus a value layer from the test visitor) and a server process over it.
// Thread-safety: one test at a time.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tests/support/server_process.hpp"
#include "tests/support/temp_dir.hpp"

namespace asbuilt::testing {

// Builds the archive `directory` (scan 0: 96 × 64; scan 1: 80 × 48 with colour and a pose,
// tile 16, value layer intensity_copy and mesh layer mesh on both); aborts the test binary on
// failure.
void BuildTestArchive(const std::string& directory);

// The API tests' server (asbuilt_api_test_server) on 127.0.0.1:0 over `archive`, with `extra`
// options (see tests/engine/api/test_server.cpp).
std::unique_ptr<ServerProcess> StartTestServer(const std::string& archive,
                                               const std::vector<std::string>& extra,
                                               const std::string& stderr_path);

}  // namespace asbuilt::testing
