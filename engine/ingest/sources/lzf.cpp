#include "engine/ingest/sources/lzf.hpp"

#include <cstring>

namespace asbuilt {

std::string LzfDecompress(std::span<const std::uint8_t> in, std::span<std::uint8_t> out) {
  std::size_t ip = 0, op = 0;
  const std::size_t in_size = in.size(), out_size = out.size();
  auto where = [&](std::size_t at) { return "byte " + std::to_string(at) + " of the LZF data: "; };
  while (ip < in_size) {
    const std::size_t control_at = ip;
    const unsigned control = in[ip++];
    if (control < 32) {
      const std::size_t length = control + 1;
      if (length > in_size - ip) return where(control_at) + "literal run past the end of the input";
      if (length > out_size - op)
        return where(control_at) + "literal run past the declared uncompressed size";
      std::memcpy(out.data() + op, in.data() + ip, length);
      ip += length;
      op += length;
      continue;
    }
    std::size_t length = control >> 5;
    if (length == 7) {
      if (ip >= in_size) return where(control_at) + "back reference cut off";
      length += in[ip++];
    }
    if (ip >= in_size) return where(control_at) + "back reference cut off";
    const std::size_t distance = ((std::size_t{control} & 31) << 8) + in[ip++] + 1;
    length += 2;
    if (distance > op) return where(control_at) + "back reference before the start of the output";
    if (length > out_size - op)
      return where(control_at) + "back reference past the declared uncompressed size";
    // Byte by byte: a reference may overlap the bytes it produces (distance < length).
    std::uint8_t* dst = out.data() + op;
    const std::uint8_t* src = dst - distance;
    for (std::size_t i = 0; i < length; ++i)
      dst[i] = src[i];
    op += length;
  }
  if (op != out_size)
    return "LZF data ends after " + std::to_string(op) + " of the " + std::to_string(out_size) +
           " declared uncompressed bytes";
  return {};
}

}  // namespace asbuilt
