#include "storage/column_coding.hpp"

#include <algorithm>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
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

void DeltaZigzagInPlace(std::size_t width, std::span<std::uint8_t> bytes) {
  switch (width) {
    case 1:
      DeltaZigzag<std::uint8_t>(bytes);
      break;
    case 2:
      DeltaZigzag<std::uint16_t>(bytes);
      break;
    case 4:
      DeltaZigzag<std::uint32_t>(bytes);
      break;
    case 8:
      DeltaZigzag<std::uint64_t>(bytes);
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
      DeltaZigzagInPlace(width, deltas);
      Shuffle(deltas, width, out.data());
      break;
    }
  }
  return out;
}

namespace {

// Gathers the byte planes, undoes zigzag and accumulates the deltas, block by block.
// Running sum of `values` starting from `carry`, written to `out`; returns the last sum. The
// scalar loop is bound by the add's latency; SSE2 sums 4 (8) lanes in log steps instead.
template <typename U>
U PrefixSum(const U* values, std::size_t n, U carry, std::uint8_t* out) {
  std::size_t j = 0;
#if defined(__SSE2__)
  if constexpr (sizeof(U) == 4 || sizeof(U) == 2) {
    constexpr std::size_t kLanes = 16 / sizeof(U);
    __m128i running = sizeof(U) == 4 ? _mm_set1_epi32(static_cast<int>(carry))
                                     : _mm_set1_epi16(static_cast<short>(carry));
    for (; j + kLanes <= n; j += kLanes) {
      __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(values + j));
      if constexpr (sizeof(U) == 4) {
        x = _mm_add_epi32(x, _mm_slli_si128(x, 4));
        x = _mm_add_epi32(x, _mm_slli_si128(x, 8));
        x = _mm_add_epi32(x, running);
        running = _mm_shuffle_epi32(x, 0xFF);
      } else {
        x = _mm_add_epi16(x, _mm_slli_si128(x, 2));
        x = _mm_add_epi16(x, _mm_slli_si128(x, 4));
        x = _mm_add_epi16(x, _mm_slli_si128(x, 8));
        x = _mm_add_epi16(x, running);
        running = _mm_shufflehi_epi16(x, 0xFF);
        running = _mm_unpackhi_epi64(running, running);
      }
      _mm_storeu_si128(reinterpret_cast<__m128i*>(out + j * sizeof(U)), x);
    }
    if (j > 0) std::memcpy(&carry, out + (j - 1) * sizeof(U), sizeof(U));
  }
#endif
  for (; j < n; ++j) {
    carry = static_cast<U>(carry + values[j]);
    Store<U>(out + j * sizeof(U), carry);
  }
  return carry;
}

#if defined(__SSE2__)
// The fused SSE2 kernels: 16 elements per step, byte planes interleaved with unpack (a transpose
// in registers), zigzag undone and the running sum taken in log steps, with no pass through
// memory in between.
inline __m128i UnzigzagEpi32(__m128i v) {
  return _mm_xor_si128(_mm_srli_epi32(v, 1),
                       _mm_sub_epi32(_mm_setzero_si128(), _mm_and_si128(v, _mm_set1_epi32(1))));
}
inline __m128i UnzigzagEpi16(__m128i v) {
  return _mm_xor_si128(_mm_srli_epi16(v, 1),
                       _mm_sub_epi16(_mm_setzero_si128(), _mm_and_si128(v, _mm_set1_epi16(1))));
}
inline __m128i ScanEpi32(__m128i x, __m128i& running) {
  x = _mm_add_epi32(x, _mm_slli_si128(x, 4));
  x = _mm_add_epi32(x, _mm_slli_si128(x, 8));
  x = _mm_add_epi32(x, running);
  running = _mm_shuffle_epi32(x, 0xFF);
  return x;
}
inline __m128i ScanEpi16(__m128i x, __m128i& running) {
  x = _mm_add_epi16(x, _mm_slli_si128(x, 2));
  x = _mm_add_epi16(x, _mm_slli_si128(x, 4));
  x = _mm_add_epi16(x, _mm_slli_si128(x, 8));
  x = _mm_add_epi16(x, running);
  running = _mm_unpackhi_epi64(_mm_shufflehi_epi16(x, 0xFF), _mm_shufflehi_epi16(x, 0xFF));
  return x;
}

// Returns how many leading elements it decoded (a multiple of 16); `carry` is the last sum.
template <typename U>
std::size_t UnshuffleUndeltaSse2(const std::uint8_t* planes, std::size_t count, std::uint8_t* out,
                                 U& carry) {
  std::size_t i = 0;
  auto load = [&](std::size_t plane) {
    return _mm_loadu_si128(reinterpret_cast<const __m128i*>(planes + plane * count + i));
  };
  auto store = [&](std::size_t element, __m128i v) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + element * sizeof(U)), v);
  };
  if constexpr (sizeof(U) == 4) {
    __m128i running = _mm_set1_epi32(static_cast<int>(carry));
    for (; i + 16 <= count; i += 16) {
      const __m128i a = load(0), b = load(1), c = load(2), d = load(3);
      const __m128i ab_lo = _mm_unpacklo_epi8(a, b), ab_hi = _mm_unpackhi_epi8(a, b);
      const __m128i cd_lo = _mm_unpacklo_epi8(c, d), cd_hi = _mm_unpackhi_epi8(c, d);
      store(i, ScanEpi32(UnzigzagEpi32(_mm_unpacklo_epi16(ab_lo, cd_lo)), running));
      store(i + 4, ScanEpi32(UnzigzagEpi32(_mm_unpackhi_epi16(ab_lo, cd_lo)), running));
      store(i + 8, ScanEpi32(UnzigzagEpi32(_mm_unpacklo_epi16(ab_hi, cd_hi)), running));
      store(i + 12, ScanEpi32(UnzigzagEpi32(_mm_unpackhi_epi16(ab_hi, cd_hi)), running));
    }
  } else if constexpr (sizeof(U) == 2) {
    __m128i running = _mm_set1_epi16(static_cast<short>(carry));
    for (; i + 16 <= count; i += 16) {
      const __m128i a = load(0), b = load(1);
      store(i, ScanEpi16(UnzigzagEpi16(_mm_unpacklo_epi8(a, b)), running));
      store(i + 8, ScanEpi16(UnzigzagEpi16(_mm_unpackhi_epi8(a, b)), running));
    }
  }
  if (i > 0) std::memcpy(&carry, out + (i - 1) * sizeof(U), sizeof(U));
  return i;
}
#endif

template <typename U>
void UnshuffleUndelta(const std::uint8_t* planes, std::size_t count, std::uint8_t* out) {
  constexpr std::size_t kBlock = 512;
  constexpr std::size_t kWidth = sizeof(U);
  U block[kBlock];
  U previous = 0;
  std::size_t done = 0;
#if defined(__SSE2__)
  if constexpr (kWidth == 4 || kWidth == 2)
    done = UnshuffleUndeltaSse2<U>(planes, count, out, previous);
#endif
  const std::uint8_t* plane[kWidth];
  for (std::size_t k = 0; k < kWidth; ++k)
    plane[k] = planes + k * count;
  for (std::size_t start = done; start < count; start += kBlock) {
    const std::size_t n = std::min(kBlock, count - start);
    // Gather and un-zigzag: no loop-carried dependency, so this vectorises.
    for (std::size_t j = 0; j < n; ++j) {
      U zigzag = plane[0][start + j];
      if constexpr (kWidth >= 2) zigzag |= static_cast<U>(U{plane[1][start + j]} << 8);
      if constexpr (kWidth >= 4) {
        zigzag |= static_cast<U>(U{plane[2][start + j]} << 16);
        zigzag |= static_cast<U>(U{plane[3][start + j]} << 24);
      }
      if constexpr (kWidth == 8)
        for (std::size_t k = 4; k < 8; ++k)
          zigzag |= static_cast<U>(U{plane[k][start + j]} << (8 * k));
      block[j] = static_cast<U>((zigzag >> 1) ^ static_cast<U>(U{0} - (zigzag & 1)));
    }
    previous = PrefixSum<U>(block, n, previous, out + start * kWidth);
  }
}

}  // namespace

Status DecodeColumnInto(std::span<const std::uint8_t> coded, std::size_t width, std::size_t count,
                        ColumnCoding coding, std::uint8_t* out) {
  if (!ValidWidth(width))
    return Status::Corruption("column element width " + std::to_string(width) + " is invalid");
  if (coded.size() != count * width)
    return Status::Corruption("column holds " + std::to_string(coded.size()) + " bytes, expected " +
                              std::to_string(count * width));
  switch (coding) {
    case ColumnCoding::kRaw:
      if (!coded.empty()) std::memcpy(out, coded.data(), coded.size());
      return Status::Ok();
    case ColumnCoding::kShuffle:
      Unshuffle(coded, width, out);
      return Status::Ok();
    case ColumnCoding::kDeltaZigzagShuffle:
      switch (width) {
        case 1:
          UnshuffleUndelta<std::uint8_t>(coded.data(), count, out);
          break;
        case 2:
          UnshuffleUndelta<std::uint16_t>(coded.data(), count, out);
          break;
        case 4:
          UnshuffleUndelta<std::uint32_t>(coded.data(), count, out);
          break;
        default:
          UnshuffleUndelta<std::uint64_t>(coded.data(), count, out);
          break;
      }
      return Status::Ok();
  }
  return Status::Corruption("column coding " + std::to_string(static_cast<int>(coding)) +
                            " is unknown");
}

Status DecodeColumn(std::span<const std::uint8_t> coded, std::size_t width, std::size_t count,
                    ColumnCoding coding, std::vector<std::uint8_t>& elements) {
  if (coded.size() != count * width || !ValidWidth(width))
    return DecodeColumnInto(coded, width, count, coding, nullptr);  // reports the error
  elements.resize(coded.size());
  return DecodeColumnInto(coded, width, count, coding, elements.data());
}

}  // namespace asbuilt
