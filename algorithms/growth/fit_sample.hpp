// FitSample: a uniform sample of a growing region in growth order, the points its refits and its
// final fit run on (surface_grower.hpp; seed 000 §4.3).
//
// Owns: the sampled points, their normals and member indices. A member joins when its index is a
// multiple of the stride; when the sample is full, every other entry goes and the stride doubles.
// Why: a refit on a region of a million points needs a few thousand of them, evenly spread along
// the growth; the sample keeps memory bounded whatever the region's size, and a roll-back
// (Truncate) is exact because the sample is in member order.
// Memory: 56 bytes per sampled point, at most `cap` of them.
// Thread-safety: a value type.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "algorithms/primitive.hpp"

namespace asbuilt {

struct FitSample {
  std::vector<Vec3> points, normals;
  std::vector<std::uint64_t> members;
  std::uint64_t stride = 1;
  std::size_t cap = 50000;

  void Add(std::uint64_t member, const Vec3& p, const Vec3& n);
  // Drops the entries of members from `size` on (the roll-back of a region).
  void Truncate(std::uint64_t size);
};

}  // namespace asbuilt
