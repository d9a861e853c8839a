// Byte sizes as users write them ("512M", "2G", "1.5GiB", "65536") and as we print them.
//
// Owns: parsing and formatting of memory budgets and sizes. Units are binary (K = 1024).
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "storage/status.hpp"

namespace asbuilt {

// Parses a decimal number with an optional unit B, K, M, G, T (optionally followed by "iB" or
// "B", any case). Fails with kInvalidArgument naming the text on anything else, on a negative or
// zero-free overflow, or on a value over 2^62 bytes.
Result<std::uint64_t> ParseByteSize(std::string_view text);

// "1.5 GiB", "512 MiB", "12 B": three significant digits at most.
std::string FormatByteSize(std::uint64_t bytes);

}  // namespace asbuilt
