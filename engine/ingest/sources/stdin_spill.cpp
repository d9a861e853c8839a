#include "engine/ingest/sources/stdin_spill.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace asbuilt {

StdinSpill::~StdinSpill() {
  if (!path_.empty()) ::unlink(path_.c_str());
}

namespace {

// Writes all of data[0, n) to `fd`; kIoError naming `path`.
Status WriteAll(int fd, const char* data, std::size_t n, const std::string& path) {
  for (std::size_t done = 0; done < n;) {
    const ssize_t put = ::write(fd, data + done, n - done);
    if (put < 0 && errno == EINTR) continue;
    if (put < 0) return Status::IoError(path + ": " + std::strerror(errno));
    done += static_cast<std::size_t>(put);
  }
  return Status::Ok();
}

}  // namespace

Status StdinSpill::Copy(const std::string& archive, std::string_view already_read) {
  path_ = archive + "/ingest-stdin.spill";
  const int out = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0600);
  if (out < 0) return Status::IoError(path_ + ": " + std::strerror(errno));
  std::vector<char> block(1u << 20);
  Status status = WriteAll(out, already_read.data(), already_read.size(), path_);
  while (status.ok()) {
    const ssize_t got = ::read(0, block.data(), block.size());
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) status = Status::IoError(std::string("standard input: ") + std::strerror(errno));
    if (got <= 0) break;
    status = WriteAll(out, block.data(), static_cast<std::size_t>(got), path_);
  }
  if (::close(out) != 0 && status.ok())
    status = Status::IoError(path_ + ": " + std::strerror(errno));
  return status;
}

}  // namespace asbuilt
