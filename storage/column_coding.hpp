// Column coding: reversible byte transforms applied to a tile column before Zstd, chosen by the
// storage benchmark (bench/storage_codec_bench.cpp; figures in storage/README.md).
//
// Owns: raw, byte-shuffle (all byte 0s, then all byte 1s, ...) and delta + zigzag + shuffle of
// fixed-width little-endian integers. Delta is modulo 2^(8·width), so it is exact for signed and
// unsigned columns alike; zigzag folds small negative deltas into small unsigned values so the
// high byte planes become runs of zeros that Zstd removes.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

enum class ColumnCoding : std::uint8_t { kRaw = 0, kShuffle = 1, kDeltaZigzagShuffle = 2 };

// Codes `count` elements of `width` bytes (1, 2, 4 or 8) stored little-endian in `elements`.
// REQUIRES: elements.size() == count * width.
std::vector<std::uint8_t> EncodeColumn(std::span<const std::uint8_t> elements, std::size_t width,
                                       ColumnCoding coding);

// Inverse of EncodeColumn. Fails with kCorruption when `coded` is not count * width bytes or
// the width is not 1, 2, 4 or 8.
Status DecodeColumn(std::span<const std::uint8_t> coded, std::size_t width, std::size_t count,
                    ColumnCoding coding, std::vector<std::uint8_t>& elements);

// As DecodeColumn, into `out`, which must hold count * width bytes (one pass: the byte planes are
// gathered, zigzag-decoded and summed in a single sweep).
// REQUIRES: out points to count * width writable bytes.
Status DecodeColumnInto(std::span<const std::uint8_t> coded, std::size_t width, std::size_t count,
                        ColumnCoding coding, std::uint8_t* out);

}  // namespace asbuilt
