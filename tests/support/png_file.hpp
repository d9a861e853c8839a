// ReadPng: a PNG read back with libpng's own reader, for tests that check what a command drew.
// Thread-safety: reentrant.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace asbuilt::testing {

struct Png {
  std::uint32_t width = 0, height = 0, channels = 0;
  std::vector<std::uint8_t> pixels;
  std::uint8_t at(std::uint32_t x, std::uint32_t y, std::uint32_t k = 0) const {
    return pixels[(std::size_t{y} * width + x) * channels + k];
  }
};

// The image in its own format (grey, grey + alpha, RGB or RGBA, 8 bits); an empty Png (width 0)
// when the file is not a PNG, with `error` saying why.
Png ReadPng(const std::string& path, std::string* error = nullptr);

}  // namespace asbuilt::testing
