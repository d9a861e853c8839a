// OutputFile: where an export writes — a file, or standard output for "-" — with the error
// handling every writer needs: writes gathered into large blocks, every failure a Status naming
// the path, and a file that was not committed (an error, a cancel) removed when the object ends,
// so an incomplete export never looks like a finished one (only a regular file is removed: never
// standard output, a device or a pipe). A regular file may also be patched: bytes already written
// rewritten in place, for formats whose header is completed at the end (LAS counts and bounds,
// E57 section lengths).
//
// Owns: the FILE, its block buffer and the removal of an uncommitted file.
// Thread-safety: one thread at a time.
#pragma once

#include <cstddef>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

class OutputFile {
 public:
  // kIoError naming `path` when it cannot be created. "-" is standard output (never removed).
  static Result<std::unique_ptr<OutputFile>> Open(const std::string& path);
  ~OutputFile();  // removes the file unless Commit() succeeded
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  // Appends `size` bytes; kIoError naming the path when the system refuses.
  Status Write(const void* data, std::size_t size);
  Status Write(const std::string& text) { return Write(text.data(), text.size()); }
  // Rewrites `size` bytes at `offset` of what was written. kInvalidArgument when the range is not
  // inside it; kUnsupported naming the path where the output cannot seek (standard output, a
  // pipe, a device); kIoError when the system refuses.
  Status Patch(std::uint64_t offset, const void* data, std::size_t size);
  bool seekable() const { return removable_; }
  // Writes out what is buffered and closes the file (flushes standard output); the file stays.
  Status Commit();

  const std::string& path() const { return path_; }
  bool is_stdout() const { return file_ == stdout; }
  std::uint64_t bytes() const { return bytes_; }

 private:
  OutputFile(std::FILE* file, std::string path) : file_(file), path_(std::move(path)) {}
  Status Drain();
  void Remove();

  static constexpr std::size_t kBlock = 1u << 20;
  std::FILE* file_;
  std::string path_;
  std::vector<char> buffer_;
  std::uint64_t bytes_ = 0;
  bool committed_ = false;
  bool removable_ = false;
};

}  // namespace asbuilt
