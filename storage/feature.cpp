#include "storage/feature.hpp"

#include <array>

namespace asbuilt {

std::string_view FeatureTypeName(const FeatureGeometry& geometry) {
  static constexpr std::array<std::string_view, std::variant_size_v<FeatureGeometry>> kNames = {
      "pipe",  "elbow", "tee",   "reducer", "cap",    "flange",
      "steel", "ball",  "prism", "box",     "boolean"};
  return kNames[geometry.index()];
}

std::string_view SectionKindName(SectionKind kind) {
  static constexpr std::array<std::string_view, 5> kNames = {"h", "channel", "angle", "bar",
                                                             "round-bar"};
  return kNames.at(static_cast<std::size_t>(kind));
}

}  // namespace asbuilt
