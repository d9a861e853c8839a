// Crc32c: the CRC-32C (Castagnoli, reflected polynomial 0x82F63B78) that E57 pages carry (ASTM
// E2807 §6) — the one implementation, computed by the E57 writer (e57_page_writer.hpp) and
// checked by the E57 reader (engine/ingest/formats/e57_pages.hpp). The SSE4.2 instruction where
// the CPU has it, else slicing-by-8 tables.
// Thread-safety: a pure function; reentrant.
#pragma once

#include <bit>
#include <cstdint>
#include <span>

namespace asbuilt {

static_assert(std::endian::native == std::endian::little, "the CRC loads words as host bytes");

std::uint32_t Crc32c(std::span<const std::uint8_t> bytes);

}  // namespace asbuilt
