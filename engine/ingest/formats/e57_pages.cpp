#include "engine/ingest/formats/e57_pages.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <vector>

namespace asbuilt {
namespace {

constexpr std::uint64_t kPagesPerRead = 256;  // 256 KiB per pread

std::uint64_t LoadLe64(const std::uint8_t* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i)
    v = (v << 8) | p[i];
  return v;
}

std::uint32_t LoadLe32(const std::uint8_t* p) {
  return std::uint32_t{p[0]} | std::uint32_t{p[1]} << 8 | std::uint32_t{p[2]} << 16 |
         std::uint32_t{p[3]} << 24;
}

Status PreadAll(int fd, std::uint8_t* out, std::size_t size, std::uint64_t offset,
                const std::string& name) {
  for (std::size_t done = 0; done < size;) {
    const ssize_t got = ::pread(fd, out + done, size - done, static_cast<off_t>(offset + done));
    if (got < 0 && errno == EINTR) continue;
    if (got < 0) return Status::IoError(name + ": read: " + std::strerror(errno));
    if (got == 0)
      return Status::BadInput(name + ": byte " + std::to_string(offset + done) +
                              ": the file shrank while it was read");
    done += static_cast<std::size_t>(got);
  }
  return Status::Ok();
}

std::string Hex(std::uint32_t v) {
  char text[16];
  std::snprintf(text, sizeof text, "0x%08x", v);
  return text;
}

}  // namespace

E57PagedFile::~E57PagedFile() {
  if (fd_ >= 0) ::close(fd_);
}

Result<std::unique_ptr<E57PagedFile>> E57PagedFile::Open(const std::string& path,
                                                         std::string name) {
  std::unique_ptr<E57PagedFile> file(new E57PagedFile());
  file->name_ = std::move(name);
  const std::string& n = file->name_;
  file->fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (file->fd_ < 0) {
    const int error = errno;
    if (error == ENOENT) return Status::NotFound(n + ": no such file");
    return Status::IoError(n + ": cannot open: " + std::strerror(error));
  }
  struct stat st {};
  if (::fstat(file->fd_, &st) != 0 || !S_ISREG(st.st_mode))
    return Status::BadInput(n + ": is not a regular file");
  file->size_ = static_cast<std::uint64_t>(st.st_size);
  if (file->size_ < 48)
    return Status::BadInput(n + ": page 0: truncated: " + std::to_string(file->size_) +
                            " bytes cannot hold the 48-byte E57 file header");
  std::uint8_t raw[48];
  ASBUILT_RETURN_IF_ERROR(PreadAll(file->fd_, raw, sizeof raw, 0, n));
  if (std::memcmp(raw, "ASTM-E57", 8) != 0)
    return Status::BadInput(n + ": byte 0: not an E57 file (no ASTM-E57 signature)");
  E57FileHeader& h = file->header_;
  h.major = LoadLe32(raw + 8);
  h.minor = LoadLe32(raw + 12);
  h.physical_length = LoadLe64(raw + 16);
  h.xml_physical_offset = LoadLe64(raw + 24);
  h.xml_logical_length = LoadLe64(raw + 32);
  h.page_size = LoadLe64(raw + 40);
  if (h.major != 1)
    return Status::Unsupported(n + ": E57 version " + std::to_string(h.major) + "." +
                               std::to_string(h.minor) + " (this build reads version 1)");
  if (h.page_size != kE57PageSize)
    return Status::BadInput(n + ": byte 40: page size " + std::to_string(h.page_size) +
                            " (E57 pages are 1024 bytes)");
  if (file->size_ < h.physical_length) {
    const std::uint64_t page = file->size_ / kE57PageSize;
    return Status::BadInput(n + ": page " + std::to_string(page) + ": truncated: the header " +
                            "declares " + std::to_string(h.physical_length) + " bytes (" +
                            std::to_string(h.physical_length / kE57PageSize) +
                            " pages), the file has " + std::to_string(file->size_));
  }
  if (file->size_ != h.physical_length)
    return Status::BadInput(n + ": byte 16: the header declares " +
                            std::to_string(h.physical_length) + " bytes, the file has " +
                            std::to_string(file->size_));
  if (h.physical_length % kE57PageSize != 0)
    return Status::BadInput(n + ": byte 16: file length " + std::to_string(h.physical_length) +
                            " is not a whole number of 1024-byte pages");
  // The header's own page is checked like any other before its fields are trusted further.
  std::uint8_t check[48];
  ASBUILT_RETURN_IF_ERROR(file->Read(0, check, "the file header"));
  if (!IsPayload(h.xml_physical_offset) || h.xml_logical_length == 0 ||
      ToLogical(h.xml_physical_offset) > file->logical_size() ||
      h.xml_logical_length > file->logical_size() - ToLogical(h.xml_physical_offset) ||
      h.xml_physical_offset < 48)
    return Status::BadInput(
        n + ": byte 24: the XML section (offset " + std::to_string(h.xml_physical_offset) + ", " +
        std::to_string(h.xml_logical_length) + " bytes) does not lie inside the file");
  return file;
}

Status E57PagedFile::Read(std::uint64_t logical, std::span<std::uint8_t> out,
                          const char* what) const {
  if (out.empty()) return Status::Ok();
  if (logical > logical_size() || out.size() > logical_size() - logical)
    return Status::BadInput(name_ + ": byte " + std::to_string(ToPhysical(logical)) + ": " + what +
                            " runs past the end of the file");
  std::uint64_t page = logical / kE57PagePayload;
  const std::uint64_t last_page = (logical + out.size() - 1) / kE57PagePayload;
  std::vector<std::uint8_t> block(
      static_cast<std::size_t>(std::min(kPagesPerRead, last_page - page + 1) * kE57PageSize));
  std::size_t written = 0;
  while (page <= last_page) {
    const std::uint64_t pages = std::min(kPagesPerRead, last_page - page + 1);
    ASBUILT_RETURN_IF_ERROR(PreadAll(fd_, block.data(),
                                     static_cast<std::size_t>(pages * kE57PageSize),
                                     page * kE57PageSize, name_));
    for (std::uint64_t i = 0; i < pages; ++i, ++page) {
      const std::uint8_t* p = block.data() + i * kE57PageSize;
      const std::uint32_t computed = Crc32c({p, kE57PagePayload});
      const std::uint32_t stored = std::uint32_t{p[1020]} << 24 | std::uint32_t{p[1021]} << 16 |
                                   std::uint32_t{p[1022]} << 8 | p[1023];
      if (computed != stored)
        return Status::BadInput(name_ + ": page " + std::to_string(page) + " (bytes " +
                                std::to_string(page * kE57PageSize) + ".." +
                                std::to_string(page * kE57PageSize + kE57PageSize - 1) +
                                "): checksum mismatch (stored " + Hex(stored) + ", computed " +
                                Hex(computed) + ") in " + what);
      const std::uint64_t page_start = page * kE57PagePayload;
      const std::uint64_t from = std::max(logical, page_start) - page_start;
      const std::uint64_t to =
          std::min<std::uint64_t>(logical + out.size(), page_start + kE57PagePayload) - page_start;
      std::memcpy(out.data() + written, p + from, static_cast<std::size_t>(to - from));
      written += static_cast<std::size_t>(to - from);
    }
  }
  return Status::Ok();
}

}  // namespace asbuilt
