// The outlines of the archive's feature model (head version) for `image --model` and `view
// --model`: every feature's outline (algorithms/model/construct/outline.hpp), world frame.
// Thread-safety: reads one snapshot.
#pragma once

#include <cstddef>
#include <vector>

#include "storage/feature.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt::cli {

// `features` is set to how many features the model has.
Result<std::vector<std::vector<Vec3>>> ModelOutlines(const TileStore& store, std::size_t& features);

}  // namespace asbuilt::cli
