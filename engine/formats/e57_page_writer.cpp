#include "engine/formats/e57_page_writer.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "engine/formats/crc32c.hpp"

namespace asbuilt {

void E57PageWriter::Seal(Page& page) {
  const std::uint32_t crc = Crc32c({page.data(), kE57WritePayload});
  for (int i = 0; i < 4; ++i)
    page[kE57WritePayload + static_cast<std::size_t>(i)] =
        static_cast<std::uint8_t>(crc >> (24 - 8 * i));
}

Status E57PageWriter::Emit() {
  Seal(page_);
  if (auto kept = kept_.find(pages_); kept != kept_.end()) kept->second = page_;
  ASBUILT_RETURN_IF_ERROR(out_.Write(page_.data(), page_.size()));
  ++pages_;
  fill_ = 0;
  page_.fill(0);
  return Status::Ok();
}

Status E57PageWriter::Write(const void* data, std::size_t size) {
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  while (size > 0) {
    const std::size_t n = std::min<std::size_t>(size, kE57WritePayload - fill_);
    std::memcpy(page_.data() + fill_, bytes, n);
    fill_ += n;
    logical_ += n;
    bytes += n;
    size -= n;
    if (fill_ == kE57WritePayload) ASBUILT_RETURN_IF_ERROR(Emit());
  }
  return Status::Ok();
}

Status E57PageWriter::PadTo(std::uint64_t alignment) {
  static constexpr std::uint8_t kZeros[64] = {};
  while (logical_ % alignment != 0) {
    const auto n = std::min<std::uint64_t>(sizeof kZeros, alignment - logical_ % alignment);
    ASBUILT_RETURN_IF_ERROR(Write(kZeros, static_cast<std::size_t>(n)));
  }
  return Status::Ok();
}

Status E57PageWriter::PadToPage() {
  if (fill_ == 0) return Status::Ok();
  logical_ += kE57WritePayload - fill_;
  return Emit();  // the rest of the page is zeros already
}

Status E57PageWriter::Patch(std::uint64_t logical, const void* data, std::size_t size) {
  if (logical + size > logical_)
    return Status::InvalidArgument(out_.path() + ": patch past the E57 bytes written");
  const auto* bytes = static_cast<const std::uint8_t*>(data);
  while (size > 0) {
    const std::uint64_t index = logical / kE57WritePayload;
    const std::size_t at = static_cast<std::size_t>(logical % kE57WritePayload);
    const std::size_t n = std::min<std::size_t>(size, kE57WritePayload - at);
    if (index == pages_) {  // still being filled
      std::memcpy(page_.data() + at, bytes, n);
    } else {
      auto kept = kept_.find(index);
      if (kept == kept_.end())
        return Status::Internal(out_.path() + ": E57 page " + std::to_string(index) +
                                " was patched but not kept");
      std::memcpy(kept->second.data() + at, bytes, n);
      Seal(kept->second);
      ASBUILT_RETURN_IF_ERROR(
          out_.Patch(index * kE57WritePageSize, kept->second.data(), kE57WritePageSize));
    }
    logical += n;
    bytes += n;
    size -= n;
  }
  return Status::Ok();
}

Status E57PageWriter::Finish() {
  return PadToPage();
}

}  // namespace asbuilt
