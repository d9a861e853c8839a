// The UTC time the CLI prints for a stored version ("2026-12-24T17:42:20Z"), as `model history`
// and `pose history` print it. Thread-safety: pure function.
#pragma once

#include <cstdint>
#include <string>

namespace asbuilt::cli {

std::string UtcTimeText(std::int64_t unix_ms);

}  // namespace asbuilt::cli
