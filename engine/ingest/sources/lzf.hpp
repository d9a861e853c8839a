// LZF decompression (the liblzf format used by PCD's binary_compressed data), for untrusted input.
//
// A stream is a sequence of runs: a control byte c < 32 is followed by c + 1 literal bytes; a
// control byte c >= 32 is a back reference of length (c >> 5) + 2 (length 7 + 2 and more takes
// one more byte) to distance ((c & 31) << 8) + next byte + 1 behind the output position.
// Every read and write is bounded: a run past the input or the output, or a reference before the
// output's start, is an error naming the input offset. Thread-safety: pure function.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace asbuilt {

// Decompresses `in` into exactly `out.size()` bytes. Returns an empty string on success, else
// what is wrong ("byte 123: back reference before the start of the output").
std::string LzfDecompress(std::span<const std::uint8_t> in, std::span<std::uint8_t> out);

}  // namespace asbuilt
