// PngWriter: an 8-bit PNG written row by row (libpng), so an image never has to be in memory.
//
// Owns: the file, libpng's state and its error handling (libpng reports errors by longjmp; every
// call into it is wrapped so a failure becomes a Status). A writer that is destroyed before
// Finish() succeeded removes its partial file.
// Thread-safety: one thread.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "storage/status.hpp"

namespace asbuilt {

enum class PngColour : std::uint8_t { kGrey = 1, kGreyAlpha = 2, kRgb = 3, kRgbAlpha = 4 };

// Images are PNG: a name ending in another image extension (x.jpg) would promise bytes it does
// not hold. kInvalidArgument for a name with an extension other than .png (any case); "-" and
// names without an extension pass.
Status CheckPngName(const std::string& path);

class PngWriter {
 public:
  // kIoError when the file cannot be created; kInvalidArgument for a zero size or a name that
  // CheckPngName refuses.
  // `compression` is zlib's level 0..9.
  static Result<std::unique_ptr<PngWriter>> Create(const std::string& path, std::uint32_t width,
                                                   std::uint32_t height, PngColour colour,
                                                   int compression = 3);
  ~PngWriter();
  PngWriter(const PngWriter&) = delete;
  PngWriter& operator=(const PngWriter&) = delete;

  // The next row, width × channels bytes. REQUIRES: fewer than height rows written so far.
  Status WriteRow(std::span<const std::uint8_t> row);
  // Ends the image. REQUIRES: all rows written.
  Status Finish();

  std::uint32_t rows_written() const { return rows_written_; }

 private:
  struct State;
  PngWriter() = default;
  std::unique_ptr<State> state_;
  std::string path_;
  std::uint32_t width_ = 0, height_ = 0, rows_written_ = 0;
  int channels_ = 1;
  bool finished_ = false;
};

}  // namespace asbuilt
