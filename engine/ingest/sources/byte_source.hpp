// ByteSource: a file read in large blocks by exact byte offsets, for binary scan formats and for
// the text headers in front of their data.
//
// Owns: buffered sequential reading with the offset of every byte handed out, so errors name the
// byte where the problem is, and Seek for another pass. Reads never trust sizes from a file's
// header: asking for more bytes than remain is kBadInput naming the offset, before anything is
// allocated for them.
// Thread-safety: one thread at a time (a pipeline's serial read stage).
#pragma once

#include <cstdint>
#include <string>

#include "storage/status.hpp"

namespace asbuilt {

class ByteSource {
 public:
  // `name` is how messages call the file (the path as the user gave it).
  static Result<ByteSource> Open(const std::string& path, std::string name);
  ByteSource(ByteSource&& other) noexcept;
  ByteSource& operator=(ByteSource&&) = delete;
  ~ByteSource();

  Status Seek(std::uint64_t offset);
  // Exactly `n` bytes into `out` (replacing its content); kBadInput "name: byte B: file ends
  // inside <what> (N bytes needed, M left)" when fewer remain.
  Status Read(std::size_t n, std::string& out, const char* what);
  Status Skip(std::uint64_t n, const char* what);
  // The next line without '\n' (and a '\r' before it); false at end of file. kBadInput when no
  // line end comes within `max_bytes` (binary data where a header line should be).
  Result<bool> ReadLine(std::string& line, std::size_t max_bytes = 1u << 16);

  std::uint64_t offset() const { return offset_; }
  std::uint64_t size() const { return size_; }
  std::uint64_t remaining() const { return size_ - offset_; }
  const std::string& name() const { return name_; }

 private:
  ByteSource() = default;
  // Makes at least `n` bytes (or all that remain) available in the buffer.
  Status Fill(std::size_t n);

  std::string name_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  std::string buffer_;
  std::size_t begin_ = 0;     // first unconsumed byte of buffer_
  std::uint64_t offset_ = 0;  // file offset of buffer_[begin_]
};

}  // namespace asbuilt
