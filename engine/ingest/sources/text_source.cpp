#include "engine/ingest/sources/text_source.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>

namespace asbuilt {
namespace {
constexpr std::size_t kBlockBytes = 4u << 20;
// No scan format has lines anywhere near this long; binary garbage does.
constexpr std::size_t kMaxLineBytes = 1u << 20;

// Newlines in [p, p + n), eight bytes at a time: bit 7 of t is set for every byte that is not
// '\n' (its low seven bits plus 0x7F carry into bit 7 unless zero, and no byte carries into the
// next), so the newlines are the clear bits.
std::uint64_t CountNewlines(const char* p, std::size_t n) {
  constexpr std::uint64_t kLow7 = 0x7F7F7F7F7F7F7F7Full, kHigh = 0x8080808080808080ull,
                          kNewlines = 0x0A0A0A0A0A0A0A0Aull;
  std::uint64_t count = 0;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t word;
    std::memcpy(&word, p + i, 8);
    const std::uint64_t x = word ^ kNewlines;
    const std::uint64_t t = ((x & kLow7) + kLow7) | x;
    count += static_cast<std::uint64_t>(__builtin_popcountll(~t & kHigh));
  }
  for (; i < n; ++i)
    count += p[i] == '\n';
  return count;
}

}  // namespace

Result<TextSource> TextSource::Open(const std::string& path) {
  TextSource source;
  source.path_ = path;
  if (path == "-") {
    source.fd_ = 0;
  } else {
    source.fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (source.fd_ < 0) {
      const int error = errno;
      if (error == ENOENT) return Status::NotFound(path + ": no such file");
      return Status::IoError(path + ": cannot open: " + std::strerror(error));
    }
    source.owns_fd_ = true;
  }
  struct stat st {};
  if (fstat(source.fd_, &st) == 0 && S_ISREG(st.st_mode)) {
    source.seekable_ = true;
    source.size_ = static_cast<std::uint64_t>(st.st_size);
#ifdef POSIX_FADV_SEQUENTIAL
    posix_fadvise(source.fd_, 0, 0, POSIX_FADV_SEQUENTIAL);
#endif
  } else if (fstat(source.fd_, &st) == 0 && S_ISDIR(st.st_mode)) {
    return Status::BadInput(path + ": is a directory");
  }
  return source;
}

TextSource::TextSource(TextSource&& other) noexcept
    : path_(std::move(other.path_)),
      fd_(std::exchange(other.fd_, -1)),
      owns_fd_(std::exchange(other.owns_fd_, false)),
      seekable_(other.seekable_),
      eof_(other.eof_),
      size_(other.size_),
      buffer_(std::move(other.buffer_)),
      begin_(other.begin_),
      offset_(other.offset_),
      line_(other.line_) {}

TextSource::~TextSource() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
}

Status TextSource::Seek(std::uint64_t offset, std::uint64_t line) {
  if (!seekable_) return Status::InvalidArgument(path_ + ": cannot resume from a pipe");
  if (::lseek(fd_, static_cast<off_t>(offset), SEEK_SET) < 0)
    return Status::IoError(path_ + ": seek to " + std::to_string(offset) + ": " +
                           std::strerror(errno));
  buffer_.clear();
  begin_ = 0;
  offset_ = offset;
  line_ = line;
  eof_ = false;
  return Status::Ok();
}

Status TextSource::Fill() {
  if (eof_) return Status::Ok();
  if (begin_ > 0) {
    buffer_.erase(0, begin_);
    begin_ = 0;
  }
  const std::size_t old_size = buffer_.size();
  buffer_.resize(old_size + kBlockBytes);
  ssize_t n;
  do {
    n = ::read(fd_, buffer_.data() + old_size, kBlockBytes);
  } while (n < 0 && errno == EINTR);
  if (n < 0) {
    buffer_.resize(old_size);
    return Status::IoError(path_ + ": read at byte " + std::to_string(offset_ + old_size) + ": " +
                           std::strerror(errno));
  }
  buffer_.resize(old_size + static_cast<std::size_t>(n));
  if (n == 0) eof_ = true;
  return Status::Ok();
}

bool TextSource::NextLine(std::string_view& line, Status* status) {
  while (true) {
    const char* start = buffer_.data() + begin_;
    const std::size_t available = buffer_.size() - begin_;
    const void* newline = std::memchr(start, '\n', available);
    if (newline || (eof_ && available > 0)) {
      const std::size_t length =
          newline ? static_cast<std::size_t>(static_cast<const char*>(newline) - start) : available;
      line = std::string_view(start, length);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      const std::size_t consumed = newline ? length + 1 : length;
      begin_ += consumed;
      offset_ += consumed;
      ++line_;
      return true;
    }
    if (eof_) return false;
    if (available > kMaxLineBytes) {
      if (status)
        *status = Status::BadInput(path_ + ": line " + std::to_string(line_ + 1) +
                                   ": no line end within 1 MiB (binary data?)");
      return false;
    }
    if (Status filled = Fill(); !filled.ok()) {
      if (status) *status = filled;
      return false;
    }
  }
}

Result<std::uint64_t> TextSource::TakeLines(std::uint64_t max_lines, std::size_t max_bytes,
                                            std::string& out) {
  out.clear();
  std::uint64_t lines = 0;
  while (lines < max_lines) {
    const char* start = buffer_.data() + begin_;
    const std::size_t available = buffer_.size() - begin_;
    std::size_t used = 0;
    // Take whole lines from what is buffered: counted in bulk up to the byte limit (one pass of
    // a word-wide count, not a call per line), cut line by line only where the line limit falls.
    std::size_t window = std::min(available, max_bytes > out.size() ? max_bytes - out.size() : 0);
    // A count that finds more lines than are left is thrown away, so the window is held to
    // about the bytes of the lines left at the lines read so far (twice, and 4 KiB at least):
    // a caller taking a few hundred lines at a time (PTX bands of a small tile) would otherwise
    // count megabytes for each.
    if (line_ + lines > 0) {
      const double per_line = static_cast<double>(offset_) / static_cast<double>(line_ + lines);
      const double wanted = 2.0 * per_line * static_cast<double>(max_lines - lines) + 4096.0;
      if (wanted < static_cast<double>(window)) window = static_cast<std::size_t>(wanted);
    }
    if (window > 0) {
      const std::uint64_t counted = CountNewlines(start, window);
      if (counted > 0 && lines + counted <= max_lines) {
        const auto* last = static_cast<const char*>(::memrchr(start, '\n', window));
        used = static_cast<std::size_t>(last - start) + 1;
        lines += counted;
      }
    }
    while (lines < max_lines && used < available && out.size() + used < max_bytes) {
      const void* newline = std::memchr(start + used, '\n', available - used);
      if (!newline) break;
      used = static_cast<std::size_t>(static_cast<const char*>(newline) - start) + 1;
      ++lines;
    }
    if (used == 0 && eof_ && available > 0 && lines < max_lines) {  // last line, no newline
      used = available;
      ++lines;
    }
    out.append(start, used);
    begin_ += used;
    offset_ += used;
    if (lines == max_lines || out.size() >= max_bytes) break;
    if (eof_ && begin_ == buffer_.size()) break;
    if (used == 0 && available > kMaxLineBytes)
      return Status::BadInput(path_ + ": line " + std::to_string(line_ + lines + 1) +
                              ": no line end within 1 MiB (binary data?)");
    ASBUILT_RETURN_IF_ERROR(Fill());
    if (eof_ && begin_ == buffer_.size()) break;
  }
  line_ += lines;
  return lines;
}

Result<std::string_view> TextSource::Peek(std::size_t bytes) {
  while (buffer_.size() - begin_ < bytes && !eof_)
    ASBUILT_RETURN_IF_ERROR(Fill());
  return std::string_view(buffer_).substr(begin_);
}

Result<bool> TextSource::AtEndIgnoringBlankLines() {
  while (true) {
    while (begin_ < buffer_.size()) {
      const char c = buffer_[begin_];
      if (c != ' ' && c != '\t' && c != '\r' && c != '\n') return false;
      if (c == '\n') ++line_;
      ++begin_;
      ++offset_;
    }
    if (eof_) return true;
    ASBUILT_RETURN_IF_ERROR(Fill());
    if (eof_ && begin_ == buffer_.size()) return true;
  }
}

}  // namespace asbuilt
