// E57PageWriter: the physical layer of an E57 file being written (ASTM E2807 §6): the logical
// byte stream cut into 1024-byte pages, each 1020 bytes of payload followed by the CRC-32C of
// them (big-endian), the last page filled with zeros. Bytes already written can be patched
// (section lengths, the file header) where their page was kept: the kept page is rewritten with
// its checksum recomputed. Memory: the page being filled plus the kept pages.
//
// Owns: the page buffer, the kept pages, the logical ↔ physical mapping of what it writes.
// Thread-safety: one thread at a time (it writes to one OutputFile).
#pragma once

#include <array>
#include <cstdint>
#include <map>

#include "engine/formats/output_file.hpp"

namespace asbuilt {

inline constexpr std::uint64_t kE57WritePageSize = 1024, kE57WritePayload = 1020;

class E57PageWriter {
 public:
  // REQUIRES: `out` is empty and outlives the writer.
  explicit E57PageWriter(OutputFile& out) : out_(out) {}

  Status Write(const void* data, std::size_t size);
  // Zeros up to the next multiple of `alignment` logical bytes (sections are 4-byte aligned).
  Status PadTo(std::uint64_t alignment);
  // Zeros up to the start of the next page (nothing when at one).
  Status PadToPage();

  std::uint64_t logical() const { return logical_; }
  static std::uint64_t ToPhysical(std::uint64_t logical) {
    return logical / kE57WritePayload * kE57WritePageSize + logical % kE57WritePayload;
  }

  // Keeps the page that holds logical byte `logical` (written or still to come) for Patch.
  void Keep(std::uint64_t logical) { kept_.try_emplace(logical / kE57WritePayload); }
  // Rewrites `size` bytes at `logical`. kInternal when a page it touches was written and not
  // kept, kInvalidArgument when the range is past what was written.
  Status Patch(std::uint64_t logical, const void* data, std::size_t size);

  // Zero-fills and writes the last page; the file's physical length is then pages × 1024.
  Status Finish();
  std::uint64_t physical_length() const { return pages_ * kE57WritePageSize; }

 private:
  using Page = std::array<std::uint8_t, kE57WritePageSize>;
  static void Seal(Page& page);  // the checksum of the payload into the last 4 bytes
  Status Emit();                 // the full current page out

  OutputFile& out_;
  Page page_{};
  std::size_t fill_ = 0;     // payload bytes in page_
  std::uint64_t pages_ = 0;  // pages written
  std::uint64_t logical_ = 0;
  std::map<std::uint64_t, Page> kept_;  // page index → its bytes, once written
};

}  // namespace asbuilt
