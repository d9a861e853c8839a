// Fuzz harness support: the readers open files by path, so each input is written to an
// anonymous in-memory file (memfd) and handed over as /proc/self/fd/N.
// Thread-safety: one per fuzz iteration.
#pragma once

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <string>

namespace asbuilt::fuzz {

class InputFile {
 public:
  InputFile(const std::uint8_t* data, std::size_t size) {
    fd_ = memfd_create("asbuilt-fuzz", 0);
    for (std::size_t done = 0; fd_ >= 0 && done < size;) {
      const ssize_t put = ::write(fd_, data + done, size - done);
      if (put <= 0) break;
      done += static_cast<std::size_t>(put);
    }
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~InputFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  bool ok() const { return fd_ >= 0; }
  const std::string& path() const { return path_; }

 private:
  int fd_ = -1;
  std::string path_;
};

}  // namespace asbuilt::fuzz
