#include "engine/ingest/sources/byte_source.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace asbuilt {
namespace {
constexpr std::size_t kBlockBytes = 4u << 20;
}  // namespace

Result<ByteSource> ByteSource::Open(const std::string& path, std::string name) {
  ByteSource source;
  source.name_ = std::move(name);
  source.fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (source.fd_ < 0) {
    const int error = errno;
    if (error == ENOENT) return Status::NotFound(source.name_ + ": no such file");
    return Status::IoError(source.name_ + ": cannot open: " + std::strerror(error));
  }
  struct stat st {};
  if (::fstat(source.fd_, &st) != 0 || !S_ISREG(st.st_mode))
    return Status::BadInput(source.name_ + ": is not a regular file");
  source.size_ = static_cast<std::uint64_t>(st.st_size);
#ifdef POSIX_FADV_SEQUENTIAL
  ::posix_fadvise(source.fd_, 0, 0, POSIX_FADV_SEQUENTIAL);
#endif
  return source;
}

ByteSource::ByteSource(ByteSource&& other) noexcept
    : name_(std::move(other.name_)),
      fd_(std::exchange(other.fd_, -1)),
      size_(other.size_),
      buffer_(std::move(other.buffer_)),
      begin_(other.begin_),
      offset_(other.offset_) {}

ByteSource::~ByteSource() {
  if (fd_ >= 0) ::close(fd_);
}

Status ByteSource::Seek(std::uint64_t offset) {
  if (offset > size_)
    return Status::Internal(name_ + ": seek to " + std::to_string(offset) + " past the end");
  buffer_.clear();
  begin_ = 0;
  offset_ = offset;
  return Status::Ok();
}

Status ByteSource::Fill(std::size_t n) {
  const std::size_t available = buffer_.size() - begin_;
  if (available >= n) return Status::Ok();
  buffer_.erase(0, begin_);
  begin_ = 0;
  const std::uint64_t want = std::min<std::uint64_t>(std::max(n, kBlockBytes), remaining());
  std::size_t have = buffer_.size();
  const std::size_t target = static_cast<std::size_t>(want);
  if (have >= target) return Status::Ok();
  buffer_.resize(target);
  while (have < target) {
    const ssize_t got =
        ::pread(fd_, buffer_.data() + have, target - have, static_cast<off_t>(offset_ + have));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) {
      buffer_.resize(have);
      return Status::IoError(name_ + ": read at byte " + std::to_string(offset_ + have) + ": " +
                             std::strerror(errno));
    }
    if (got == 0) break;  // the file shrank under us; callers see too few bytes
    have += static_cast<std::size_t>(got);
  }
  buffer_.resize(have);
  return Status::Ok();
}

Status ByteSource::Read(std::size_t n, std::string& out, const char* what) {
  if (n > remaining())
    return Status::BadInput(name_ + ": byte " + std::to_string(offset_) + ": file ends inside " +
                            what + " (" + std::to_string(n) + " bytes needed, " +
                            std::to_string(remaining()) + " left)");
  ASBUILT_RETURN_IF_ERROR(Fill(n));
  if (buffer_.size() - begin_ < n)
    return Status::BadInput(name_ + ": byte " + std::to_string(offset_) +
                            ": file ends early (it changed while being read?)");
  out.assign(buffer_, begin_, n);
  begin_ += n;
  offset_ += n;
  return Status::Ok();
}

Status ByteSource::Skip(std::uint64_t n, const char* what) {
  if (n > remaining())
    return Status::BadInput(name_ + ": byte " + std::to_string(offset_) + ": file ends inside " +
                            what + " (" + std::to_string(n) + " bytes needed, " +
                            std::to_string(remaining()) + " left)");
  const std::size_t available = buffer_.size() - begin_;
  if (n <= available) {
    begin_ += static_cast<std::size_t>(n);
    offset_ += n;
    return Status::Ok();
  }
  return Seek(offset_ + n);
}

Result<bool> ByteSource::ReadLine(std::string& line, std::size_t max_bytes) {
  line.clear();
  std::size_t scanned = 0;
  while (true) {
    const char* start = buffer_.data() + begin_;
    const std::size_t available = buffer_.size() - begin_;
    const void* newline = std::memchr(start + scanned, '\n', available - scanned);
    if (newline) {
      const auto length = static_cast<std::size_t>(static_cast<const char*>(newline) - start);
      if (length > max_bytes) break;
      line.assign(start, length);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      begin_ += length + 1;
      offset_ += length + 1;
      return true;
    }
    scanned = available;
    if (available > max_bytes) break;
    if (available == remaining()) {  // last line without a newline
      if (available == 0) return false;
      line.assign(start, available);
      if (!line.empty() && line.back() == '\r') line.pop_back();
      begin_ += available;
      offset_ += available;
      return true;
    }
    ASBUILT_RETURN_IF_ERROR(Fill(available + 1));
  }
  return Status::BadInput(name_ + ": byte " + std::to_string(offset_) + ": no line end within " +
                          std::to_string(max_bytes) + " bytes where a header line should be");
}

}  // namespace asbuilt
