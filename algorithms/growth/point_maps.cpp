#include "algorithms/growth/point_maps.hpp"

namespace asbuilt {

void PointMaps::Ensure(const SurfaceTile& t) {
  if (label_[t.index].size() != t.size()) {
    label_[t.index].assign(t.size(), 0);
    stamp_[t.index].assign(t.size(), 0);
  }
}

}  // namespace asbuilt
