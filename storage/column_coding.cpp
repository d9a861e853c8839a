#include "storage/column_coding.hpp"

#include <cassert>
#include <cstring>
#include <string>

namespace asbuilt {
namespace {

template <typename U>
U Load(const std::uint8_t* at) {
  U value;
  std::memcpy(&value, at, sizeof(U));  // little-endian hosts only (x86-64, AArch64)
  return value;
}

template <typename U>
void Store(std::uint8_t* at, U value) {
  std::memcpy(at, &value, sizeof(U));
}

template <typename U>
void DeltaZigzag(std::span<std::uint8_t> bytes) {
  using S = std::make_signed_t<U>;
  constexpr int kBits = 8 * sizeof(U);
  U previous = 0;
  for (std::size_t i = 0; i < bytes.size(); i += sizeof(U)) {
    const U value = Load<U>(&bytes[i]);
    const U delta = static_cast<U>(value - previous);
    const S signed_delta = static_cast<S>(delta);
    const U zigzag =
        static_cast<U>(static_cast<U>(delta << 1) ^ static_cast<U>(signed_delta >> (kBits - 1)));
    Store<U>(&bytes[i], zigzag);
    previous = value;
  }
}

template <typename U>
void UndoDeltaZigzag(std::span<std::uint8_t> bytes) {
  U previous = 0;
  for (std::size_t i = 0; i < bytes.size(); i += sizeof(U)) {
    const U zigzag = Load<U>(&bytes[i]);
    const U delta = static_cast<U>((zigzag >> 1) ^ static_cast<U>(U{0} - (zigzag & 1)));
    previous = static_cast<U>(previous + delta);
    Store<U>(&bytes[i], previous);
  }
}

void ForWidth(std::size_t width, std::span<std::uint8_t> bytes, bool undo) {
  switch (width) {
    case 1:
      undo ? UndoDeltaZigzag<std::uint8_t>(bytes) : DeltaZigzag<std::uint8_t>(bytes);
      break;
    case 2:
      undo ? UndoDeltaZigzag<std::uint16_t>(bytes) : DeltaZigzag<std::uint16_t>(bytes);
      break;
    case 4:
      undo ? UndoDeltaZigzag<std::uint32_t>(bytes) : DeltaZigzag<std::uint32_t>(bytes);
      break;
    case 8:
      undo ? UndoDeltaZigzag<std::uint64_t>(bytes) : DeltaZigzag<std::uint64_t>(bytes);
      break;
    default:
      assert(false && "width checked by the caller");
  }
}

void Shuffle(std::span<const std::uint8_t> in, std::size_t width, std::uint8_t* out) {
  const std::size_t count = in.size() / width;
  for (std::size_t plane = 0; plane < width; ++plane)
    for (std::size_t i = 0; i < count; ++i)
      out[plane * count + i] = in[i * width + plane];
}

void Unshuffle(std::span<const std::uint8_t> in, std::size_t width, std::uint8_t* out) {
  const std::size_t count = in.size() / width;
  for (std::size_t plane = 0; plane < width; ++plane)
    for (std::size_t i = 0; i < count; ++i)
      out[i * width + plane] = in[plane * count + i];
}

bool ValidWidth(std::size_t width) {
  return width == 1 || width == 2 || width == 4 || width == 8;
}

}  // namespace

std::vector<std::uint8_t> EncodeColumn(std::span<const std::uint8_t> elements, std::size_t width,
                                       ColumnCoding coding) {
  assert(ValidWidth(width) && elements.size() % width == 0);
  std::vector<std::uint8_t> out(elements.size());
  switch (coding) {
    case ColumnCoding::kRaw:
      if (!elements.empty()) std::memcpy(out.data(), elements.data(), elements.size());
      break;
    case ColumnCoding::kShuffle:
      Shuffle(elements, width, out.data());
      break;
    case ColumnCoding::kDeltaZigzagShuffle: {
      std::vector<std::uint8_t> deltas(elements.begin(), elements.end());
      ForWidth(width, deltas, /*undo=*/false);
      Shuffle(deltas, width, out.data());
      break;
    }
  }
  return out;
}

Status DecodeColumn(std::span<const std::uint8_t> coded, std::size_t width, std::size_t count,
                    ColumnCoding coding, std::vector<std::uint8_t>& elements) {
  if (!ValidWidth(width))
    return Status::Corruption("column element width " + std::to_string(width) + " is invalid");
  if (coded.size() != count * width)
    return Status::Corruption("column holds " + std::to_string(coded.size()) + " bytes, expected " +
                              std::to_string(count * width));
  elements.resize(coded.size());
  switch (coding) {
    case ColumnCoding::kRaw:
      if (!coded.empty()) std::memcpy(elements.data(), coded.data(), coded.size());
      return Status::Ok();
    case ColumnCoding::kShuffle:
      Unshuffle(coded, width, elements.data());
      return Status::Ok();
    case ColumnCoding::kDeltaZigzagShuffle:
      Unshuffle(coded, width, elements.data());
      ForWidth(width, elements, /*undo=*/true);
      return Status::Ok();
  }
  return Status::Corruption("column coding " + std::to_string(static_cast<int>(coding)) +
                            " is unknown");
}

}  // namespace asbuilt
