#include "engine/formats/output_file.hpp"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <string>

namespace asbuilt {

Result<std::unique_ptr<OutputFile>> OutputFile::Open(const std::string& path) {
  std::FILE* file = path == "-" ? stdout : std::fopen(path.c_str(), "wb");
  if (!file) return Status::IoError(path + ": cannot create: " + std::strerror(errno));
  std::unique_ptr<OutputFile> out(new OutputFile(file, path));
  // Only a regular file is ever removed: never a device or a pipe the user named.
  struct stat info {};
  out->removable_ = file != stdout && ::fstat(::fileno(file), &info) == 0 && S_ISREG(info.st_mode);
  return out;
}

void OutputFile::Remove() {
  if (removable_) std::remove(path_.c_str());
}

OutputFile::~OutputFile() {
  if (committed_ || !file_) return;
  if (file_ == stdout) {
    std::fflush(stdout);
    return;
  }
  std::fclose(file_);
  Remove();
}

Status OutputFile::Drain() {
  if (buffer_.empty()) return Status::Ok();
  const std::size_t written = std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  const bool complete = written == buffer_.size();
  buffer_.clear();
  if (!complete) return Status::IoError(path_ + ": write failed: " + std::strerror(errno));
  return Status::Ok();
}

Status OutputFile::Write(const void* data, std::size_t size) {
  if (buffer_.size() + size > kBlock) ASBUILT_RETURN_IF_ERROR(Drain());
  const char* bytes = static_cast<const char*>(data);
  if (size >= kBlock) {  // large writes bypass the buffer
    if (std::fwrite(bytes, 1, size, file_) != size)
      return Status::IoError(path_ + ": write failed: " + std::strerror(errno));
  } else {
    buffer_.insert(buffer_.end(), bytes, bytes + size);
  }
  bytes_ += size;
  return Status::Ok();
}

Status OutputFile::Patch(std::uint64_t offset, const void* data, std::size_t size) {
  if (offset + size > bytes_ || offset + size < offset)
    return Status::InvalidArgument(path_ + ": patch of bytes " + std::to_string(offset) + ".." +
                                   std::to_string(offset + size) + " past the " +
                                   std::to_string(bytes_) + " written");
  if (!removable_ || !file_)
    return Status::Unsupported(
        (file_ == stdout ? std::string("standard output") : path_) +
        ": this format completes its header at the end and needs a regular file to write to");
  ASBUILT_RETURN_IF_ERROR(Drain());
  if (::fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 ||
      std::fwrite(data, 1, size, file_) != size || ::fseeko(file_, 0, SEEK_END) != 0)
    return Status::IoError(path_ + ": rewriting bytes " + std::to_string(offset) +
                           " failed: " + std::strerror(errno));
  return Status::Ok();
}

Status OutputFile::Commit() {
  ASBUILT_RETURN_IF_ERROR(Drain());
  const bool failed = std::fflush(file_) != 0 || std::ferror(file_);
  if (file_ != stdout) {
    const bool closed = std::fclose(file_) == 0;
    file_ = nullptr;
    if (failed || !closed) {
      Remove();
      return Status::IoError(path_ + ": write failed: " + std::strerror(errno));
    }
  } else if (failed) {
    return Status::IoError("standard output: write failed: " + std::string(std::strerror(errno)));
  }
  committed_ = true;
  return Status::Ok();
}

}  // namespace asbuilt
