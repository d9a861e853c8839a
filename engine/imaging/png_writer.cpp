#include "engine/imaging/png_writer.hpp"

#include <png.h>

#include <cassert>
#include <cctype>
#include <cerrno>
#include <csetjmp>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

namespace asbuilt {

struct PngWriter::State {
  std::FILE* file = nullptr;
  png_structp png = nullptr;
  png_infop info = nullptr;
  char message[256] = {};
};

namespace {

// libpng's error callback: keep the message, then unwind to the setjmp of the failing call.
void OnPngError(png_structp png, png_const_charp message) {
  auto* text = static_cast<char*>(png_get_error_ptr(png));
  std::snprintf(text, 256, "%s", message);
  png_longjmp(png, 1);
}

void OnPngWarning(png_structp, png_const_charp) {}

// The calls into libpng, each behind its own setjmp. They hold no C++ objects with destructors,
// so the longjmp skips nothing (the rule for mixing longjmp with C++).
bool StartImage(png_structp png, png_infop info, std::FILE* file, std::uint32_t width,
                std::uint32_t height, int colour_type, int compression) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, file);
  png_set_compression_level(png, compression);
  // The Sub filter alone: on scan images it compresses as well as libpng's adaptive choice among
  // all five (measured: 14.29 vs 14.32 MB for an 8192 x 4096 reflectance image) at less cost, and
  // deflate is the one serial stage of a streamed render.
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_IHDR(png, info, width, height, 8, colour_type, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  return true;
}

bool PutRow(png_structp png, const std::uint8_t* row) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_write_row(png, row);
  return true;
}

bool EndImage(png_structp png, png_infop info) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_write_end(png, info);
  return true;
}

}  // namespace

Status CheckPngName(const std::string& path) {
  if (path == "-") return Status::Ok();
  const std::string name = std::filesystem::path(path).filename().string();
  const auto dot = name.rfind('.');
  if (dot == std::string::npos || dot == 0) return Status::Ok();
  std::string extension = name.substr(dot + 1);
  for (char& c : extension)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (extension == "png") return Status::Ok();
  return Status::InvalidArgument(path + ": images are written as PNG, not ." + extension +
                                 "; name the output .png (or convert it afterwards)");
}

Result<std::unique_ptr<PngWriter>> PngWriter::Create(const std::string& path, std::uint32_t width,
                                                     std::uint32_t height, PngColour colour,
                                                     int compression) {
  if (width == 0 || height == 0)
    return Status::InvalidArgument("a PNG needs a non-zero width and height");
  if (width > 0x7fffffffu || height > 0x7fffffffu)
    return Status::InvalidArgument("a PNG is at most 2^31 - 1 pixels wide and high");
  ASBUILT_RETURN_IF_ERROR(CheckPngName(path));
  std::unique_ptr<PngWriter> writer(new PngWriter());
  writer->state_ = std::make_unique<State>();
  writer->path_ = path;
  writer->width_ = width;
  writer->height_ = height;
  writer->channels_ = static_cast<int>(colour);
  State& s = *writer->state_;
  s.file = std::fopen(path.c_str(), "wb");
  if (!s.file) return Status::IoError(path + ": cannot create: " + std::strerror(errno));
  s.png = png_create_write_struct(PNG_LIBPNG_VER_STRING, s.message, OnPngError, OnPngWarning);
  if (s.png) s.info = png_create_info_struct(s.png);
  if (!s.png || !s.info) return Status::Internal("libpng could not allocate its state");
  const int colour_type = colour == PngColour::kGrey        ? PNG_COLOR_TYPE_GRAY
                          : colour == PngColour::kGreyAlpha ? PNG_COLOR_TYPE_GRAY_ALPHA
                          : colour == PngColour::kRgbAlpha  ? PNG_COLOR_TYPE_RGB_ALPHA
                                                            : PNG_COLOR_TYPE_RGB;
  if (!StartImage(s.png, s.info, s.file, width, height, colour_type, compression))
    return Status::IoError(path + ": " + s.message);
  return writer;
}

PngWriter::~PngWriter() {
  if (!state_) return;
  if (state_->png) png_destroy_write_struct(&state_->png, state_->info ? &state_->info : nullptr);
  if (state_->file) std::fclose(state_->file);
  if (!finished_) std::remove(path_.c_str());
}

Status PngWriter::WriteRow(std::span<const std::uint8_t> row) {
  assert(rows_written_ < height_);
  if (row.size() != std::size_t{width_} * static_cast<std::size_t>(channels_))
    return Status::Internal(
        "PNG row of " + std::to_string(row.size()) + " bytes, expected " +
        std::to_string(std::size_t{width_} * static_cast<std::size_t>(channels_)));
  if (!PutRow(state_->png, row.data())) return Status::IoError(path_ + ": " + state_->message);
  ++rows_written_;
  return Status::Ok();
}

Status PngWriter::Finish() {
  assert(rows_written_ == height_);
  if (!EndImage(state_->png, state_->info)) return Status::IoError(path_ + ": " + state_->message);
  png_destroy_write_struct(&state_->png, &state_->info);
  state_->png = nullptr;
  state_->info = nullptr;
  const bool failed = std::fflush(state_->file) != 0 || std::ferror(state_->file);
  const int error = errno;
  const bool closed = std::fclose(state_->file) == 0;
  state_->file = nullptr;
  if (failed || !closed) return Status::IoError(path_ + ": write failed: " + std::strerror(error));
  finished_ = true;
  return Status::Ok();
}

}  // namespace asbuilt
