// PointMaps: the label (a region's id, 0 for none) and visit stamp of every point of a scan, one
// array pair per tile, allocated when a tile is first seen — the region membership of lattice
// growth (lattice_neighbourhood.hpp) and automatic detection (algorithms/detect.hpp).
//
// Owns: the two arrays per tile, and keeping them within a byte budget. Stamp: the growth attempt
// that last looked at the point (low 30 bits) and two flags the caller may use (bits 30 and 31).
// Why flat arrays per tile rather than a hash set: detection labels every point of a scan, and a
// tile's arrays are 8 bytes a point with O(1) access.
// Why packed tiles: a scan of 200 M points needs 1.6 GB of maps, while growth works in a few tiles
// at a time. Past the budget, Ensure() packs the tiles used least recently (both arrays,
// losslessly, in the store's Zstd blob frame, storage/blob_codec.hpp: a tile of a few labels packs
// to a few hundred bytes) and any access to a packed tile unpacks it first — so no result depends
// on the budget. References from Label()/Stamp() stay valid until the next Ensure(). Memory:
// resident tiles 8 bytes a point, at most max(budget, the tiles used since the last Ensure that
// packed), plus the packed tiles (packed_bytes()). Thread-safety: one thread per object.
#pragma once

#include <cstdint>
#include <vector>

#include "algorithms/surface_tiles.hpp"

namespace asbuilt {

class PointMaps {
 public:
  static constexpr std::uint32_t kAttemptMask = (1u << 30) - 1;
  static constexpr std::uint32_t kFlagA = 1u << 30, kFlagB = 1u << 31;

  // `budget_bytes` bounds the resident arrays (unbounded by default).
  explicit PointMaps(std::uint32_t tiles, std::uint64_t budget_bytes = UINT64_MAX);
  // Allocates (or unpacks) t's arrays and marks them used; packs the least recently used other
  // tiles while the resident arrays exceed the budget.
  void Ensure(const SurfaceTile& t);
  std::uint32_t& Label(SurfacePoint p) { return Resident(p.tile).label[p.point]; }
  std::uint32_t Label(SurfacePoint p) const { return Resident(p.tile).label[p.point]; }
  std::uint32_t& Stamp(SurfacePoint p) { return Resident(p.tile).stamp[p.point]; }

  std::uint32_t tile_count() const { return static_cast<std::uint32_t>(tiles_.size()); }
  // Tile t's labels (empty for a tile never seen), unpacked into `out`; and the arrays released.
  void TakeLabels(std::uint32_t t, std::vector<std::uint32_t>& out);

  std::uint64_t resident_bytes() const { return resident_bytes_; }
  std::uint64_t packed_bytes() const { return packed_bytes_; }
  std::uint64_t peak_bytes() const { return peak_bytes_; }  // resident + packed, at most
  std::uint64_t packs() const { return packs_; }
  // Ok, or kInternal when a packed tile failed to unpack (its arrays then read as zero).
  const Status& status() const { return status_; }

 private:
  struct TileMaps {
    std::vector<std::uint32_t> label, stamp;
    std::vector<std::uint8_t> packed;  // non-empty while packed
    std::size_t points = 0;            // of the packed arrays
    std::uint64_t used = 0;            // the Ensure() tick of its last use
  };
  TileMaps& Resident(std::uint32_t t) const {
    TileMaps& m = tiles_[t];
    if (!m.packed.empty()) Unpack(t);
    return m;
  }
  void Pack(std::uint32_t t);
  void Unpack(std::uint32_t t) const;
  void Trim(std::uint32_t keep, std::uint64_t incoming);

  // Mutable: whether a tile is packed is not observable through Label()/Stamp().
  mutable std::vector<TileMaps> tiles_;
  mutable std::vector<std::uint32_t> resident_;  // tiles holding arrays
  mutable std::uint64_t resident_bytes_ = 0, packed_bytes_ = 0, peak_bytes_ = 0;
  mutable Status status_;
  std::uint64_t budget_ = 0, tick_ = 0, packs_ = 0;
};

}  // namespace asbuilt
