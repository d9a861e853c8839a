#include "tools/simulator/byte_sink.hpp"

#include <cerrno>
#include <cstring>

namespace asbuilt::sim {

Result<std::unique_ptr<FileSink>> FileSink::Open(const std::string& path) {
  if (path == "-") return std::unique_ptr<FileSink>(new FileSink(stdout, "standard output", false));
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (file == nullptr) return Status::IoError(path + ": cannot create: " + std::strerror(errno));
  return std::unique_ptr<FileSink>(new FileSink(file, path, true));
}

FileSink::~FileSink() {
  if (file_ != nullptr && owned_) std::fclose(file_);
}

Status FileSink::Write(std::string_view bytes) {
  if (file_ == nullptr) return Status::Internal(path_ + ": write after close");
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    return Status::IoError(path_ + ": write failed: " + std::strerror(errno));
  bytes_written_ += bytes.size();
  return Status::Ok();
}

Status FileSink::Close() {
  if (file_ == nullptr) return Status::Ok();
  std::FILE* file = file_;
  file_ = nullptr;
  const bool flushed = std::fflush(file) == 0;
  const int flush_errno = errno;
  const bool closed = !owned_ || std::fclose(file) == 0;
  if (!flushed) return Status::IoError(path_ + ": flush failed: " + std::strerror(flush_errno));
  if (!closed) return Status::IoError(path_ + ": close failed: " + std::strerror(errno));
  return Status::Ok();
}

}  // namespace asbuilt::sim
