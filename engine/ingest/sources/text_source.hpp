// TextSource: a text file (or standard input) read in large blocks and handed out by lines.
//
// Owns: buffered reading with an exact byte offset and line number for every line handed out,
// so errors can name their position and resume can restart at a committed byte offset.
// Lines end at '\n' (a preceding '\r' is dropped); the last line may lack its newline.
// Thread-safety: one thread at a time (the ingest pipeline's serial read stage).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "storage/status.hpp"

namespace asbuilt {

class TextSource {
 public:
  // `path` "-" reads standard input. kNotFound / kIoError name the path.
  static Result<TextSource> Open(const std::string& path);
  TextSource(TextSource&& other) noexcept;
  TextSource& operator=(TextSource&&) = delete;
  ~TextSource();

  // Positions at `offset` (a line start recorded earlier) with line number `line`.
  // kInvalidArgument for standard input, which cannot seek.
  Status Seek(std::uint64_t offset, std::uint64_t line);

  // Next line without its terminator; false at end of input (or with *status set on a read error).
  bool NextLine(std::string_view& line, Status* status);

  // Moves up to `max_lines` whole lines (at most about `max_bytes`, at least one line) into
  // `out`, terminators included. Returns the number of lines taken; 0 at end of input.
  Result<std::uint64_t> TakeLines(std::uint64_t max_lines, std::size_t max_bytes, std::string& out);

  // Reads ahead until at least `bytes` are buffered (or the input ends) without consuming
  // anything; returns everything buffered. Lets standard input be sniffed and then streamed.
  Result<std::string_view> Peek(std::size_t bytes);

  // Skips blank lines; true when only whitespace remains.
  Result<bool> AtEndIgnoringBlankLines();

  std::uint64_t offset() const { return offset_; }         // of the next unread byte
  std::uint64_t line_number() const { return line_ + 1; }  // 1-based number of the next line
  std::uint64_t size_bytes() const { return size_; }       // 0 for pipes
  bool seekable() const { return seekable_; }
  const std::string& path() const { return path_; }

 private:
  TextSource() = default;
  // Appends the next block of input to the buffer (sets eof_ at the end).
  Status Fill();

  std::string path_;
  int fd_ = -1;
  bool owns_fd_ = false, seekable_ = false, eof_ = false;
  std::uint64_t size_ = 0;
  std::string buffer_;
  std::size_t begin_ = 0;     // first unconsumed byte in buffer_
  std::uint64_t offset_ = 0;  // file offset of buffer_[begin_]
  std::uint64_t line_ = 0;    // lines consumed so far
};

}  // namespace asbuilt
