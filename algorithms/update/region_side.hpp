// RegionSide: which way a changed region of the sector lies against the solid model — the one
// notion that segmentation (a region's mean K), closing (which side the cover goes) and the
// Boolean update (difference or union) share (seed 001 §4.5–4.8).
//
// Owns: the enum, its names and their parsing.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <string_view>

#include "storage/status.hpp"

namespace asbuilt {

enum class RegionSide : std::uint8_t {
  kRemoved,  // material lost: the patch lies inside the model (K < 0); H = S − G*
  kAdded,    // material added: the patch lies outside the model (K > 0); H = S ∪ G*
};

std::string_view RegionSideName(RegionSide side);  // "removed" | "added"
// "removed" | "added"; kInvalidArgument otherwise.
Result<RegionSide> ParseRegionSide(std::string_view text);

}  // namespace asbuilt
