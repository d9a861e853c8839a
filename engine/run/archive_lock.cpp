#include "engine/run/archive_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace asbuilt {
namespace {

// What the holder wrote into the lock file ("normals, pid 1234"), or "" when unreadable.
std::string Holder(int fd) {
  char text[256];
  const ssize_t n = ::pread(fd, text, sizeof text - 1, 0);
  if (n <= 0) return "";
  std::string holder(text, static_cast<std::size_t>(n));
  while (!holder.empty() && (holder.back() == '\n' || holder.back() == '\0'))
    holder.pop_back();
  return holder;
}

}  // namespace

Result<ArchiveLock> ArchiveLock::Acquire(const std::string& archive, std::string_view job) {
  const std::string path = archive + "/writer.lock";
  const int fd = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return Status::IoError(path + ": " + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    const std::string holder = Holder(fd);
    ::close(fd);
    return Status::InvalidArgument(archive + ": another job is writing to this archive" +
                                   (holder.empty() ? "" : " (" + holder + ")") +
                                   "; wait for it to finish");
  }
  const std::string text = std::string(job) + ", pid " + std::to_string(::getpid()) + "\n";
  // The description is a courtesy for the next job's message; failing to write it is harmless.
  if (::ftruncate(fd, 0) == 0) {
    [[maybe_unused]] const ssize_t written = ::pwrite(fd, text.data(), text.size(), 0);
  }
  return ArchiveLock(fd);
}

ArchiveLock::ArchiveLock(ArchiveLock&& other) noexcept : fd_(other.fd_) {
  other.fd_ = -1;
}

ArchiveLock& ArchiveLock::operator=(ArchiveLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

ArchiveLock::~ArchiveLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

}  // namespace asbuilt
