// E57 physical layer (ASTM E2807 §6): a file of 1024-byte pages, each 1020 bytes of payload and a
// CRC-32C of them (big-endian) in its last 4 bytes; the file header in page 0.
//
// Owns: opening an E57 file and checking its 48-byte header (signature "ASTM-E57", version 1.x,
// declared length = the file's length, page size 1024, XML section inside the file), the mapping
// between physical offsets (in the file) and logical offsets (in the concatenated payloads), and
// reading logical byte ranges with the checksum of every page touched verified first. Errors are
// kBadInput naming the file and the page (a checksum mismatch, a truncated file) or the byte.
// Thread-safety: Read is reentrant (pread, no shared state); the object is immutable once open.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "engine/formats/crc32c.hpp"  // the pages' checksum
#include "storage/status.hpp"

namespace asbuilt {

inline constexpr std::uint64_t kE57PageSize = 1024;
inline constexpr std::uint64_t kE57PagePayload = 1020;

struct E57FileHeader {
  std::uint32_t major = 0, minor = 0;
  std::uint64_t physical_length = 0;
  std::uint64_t xml_physical_offset = 0;
  std::uint64_t xml_logical_length = 0;
  std::uint64_t page_size = 0;
};

class E57PagedFile {
 public:
  // `name` is how messages call the file. kBadInput when the header is not a valid E57 header
  // or the file's length disagrees with it (naming the first incomplete page of a truncated file).
  static Result<std::unique_ptr<E57PagedFile>> Open(const std::string& path, std::string name);
  ~E57PagedFile();
  E57PagedFile(const E57PagedFile&) = delete;
  E57PagedFile& operator=(const E57PagedFile&) = delete;

  const E57FileHeader& header() const { return header_; }
  const std::string& name() const { return name_; }
  std::uint64_t physical_size() const { return size_; }
  // Payload bytes of all pages: logical offsets are below this.
  std::uint64_t logical_size() const { return size_ / kE57PageSize * kE57PagePayload; }

  // A physical offset inside a page's payload (not its checksum), as logical offset.
  static bool IsPayload(std::uint64_t physical) {
    return physical % kE57PageSize < kE57PagePayload;
  }
  static std::uint64_t ToLogical(std::uint64_t physical) {
    return physical / kE57PageSize * kE57PagePayload + physical % kE57PageSize;
  }
  static std::uint64_t ToPhysical(std::uint64_t logical) {
    return logical / kE57PagePayload * kE57PageSize + logical % kE57PagePayload;
  }

  // `out.size()` logical bytes from `logical`. kBadInput "name: page P: checksum mismatch ..."
  // when a page touched fails its CRC, "name: byte B: <what> runs past the end of the file" when
  // the range does not fit.
  Status Read(std::uint64_t logical, std::span<std::uint8_t> out, const char* what) const;

 private:
  E57PagedFile() = default;

  std::string name_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  E57FileHeader header_;
};

}  // namespace asbuilt
