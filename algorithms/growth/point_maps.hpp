// PointMaps: the label (a region's id, 0 for none) and visit stamp of every point of a scan, one
// array pair per tile, allocated when a tile is first seen — the region membership of lattice
// growth (lattice_neighbourhood.hpp) and automatic detection (algorithms/detect.hpp).
//
// Owns: the two arrays per tile. Stamp: the growth attempt that last looked at the point (low
// 30 bits) and two flags the caller may use (bits 30 and 31).
// Why flat arrays per tile rather than a hash set: detection labels every point of a scan, and a
// tile's arrays are 8 bytes a point with O(1) access.
// Memory: 8 bytes per point of each tile seen.
// Thread-safety: one thread per object.
#pragma once

#include <cstdint>
#include <vector>

#include "algorithms/surface_tiles.hpp"

namespace asbuilt {

class PointMaps {
 public:
  static constexpr std::uint32_t kAttemptMask = (1u << 30) - 1;
  static constexpr std::uint32_t kFlagA = 1u << 30, kFlagB = 1u << 31;

  explicit PointMaps(std::uint32_t tiles) : label_(tiles), stamp_(tiles) {}
  void Ensure(const SurfaceTile& t);
  std::uint32_t& Label(SurfacePoint p) { return label_[p.tile][p.point]; }
  std::uint32_t Label(SurfacePoint p) const { return label_[p.tile][p.point]; }
  std::uint32_t& Stamp(SurfacePoint p) { return stamp_[p.tile][p.point]; }
  std::vector<std::vector<std::uint32_t>>& labels() { return label_; }

 private:
  std::vector<std::vector<std::uint32_t>> label_, stamp_;
};

}  // namespace asbuilt
