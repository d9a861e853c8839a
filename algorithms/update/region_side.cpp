#include "algorithms/update/region_side.hpp"

#include <string>

namespace asbuilt {

std::string_view RegionSideName(RegionSide side) {
  return side == RegionSide::kRemoved ? "removed" : "added";
}

Result<RegionSide> ParseRegionSide(std::string_view text) {
  if (text == "removed") return RegionSide::kRemoved;
  if (text == "added") return RegionSide::kAdded;
  return Status::InvalidArgument("side '" + std::string(text) +
                                 "' is neither 'removed' nor 'added'");
}

}  // namespace asbuilt
