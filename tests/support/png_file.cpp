#include "tests/support/png_file.hpp"

#include <png.h>

#include <cstring>

namespace asbuilt::testing {

Png ReadPng(const std::string& path, std::string* error) {
  png_image image;
  std::memset(&image, 0, sizeof image);
  image.version = PNG_IMAGE_VERSION;
  Png png;
  if (!png_image_begin_read_from_file(&image, path.c_str())) {
    if (error) *error = path + ": " + image.message;
    return png;
  }
  png.width = image.width;
  png.height = image.height;
  png.channels = PNG_IMAGE_SAMPLE_CHANNELS(image.format);
  png.pixels.resize(PNG_IMAGE_SIZE(image));
  if (!png_image_finish_read(&image, nullptr, png.pixels.data(), 0, nullptr)) {
    if (error) *error = path + ": " + image.message;
    return Png{};
  }
  return png;
}

}  // namespace asbuilt::testing
