// CellBand: a rectangle of a scan's grid cells holding at most one point each, cut into finished
// PointTiles when complete.
//
// Owns: the open cells (quantised scanner-frame coordinates, intensity, colour) of the columns
// [first_column, first_column + width) × rows [first_row, first_row + height), stored column by
// column (a band of columns is contiguous, and scanner-ordered input fills it sequentially), the
// nearest-wins rule for binned input (the point nearer the origin keeps the cell; the farther is
// occluded and counted as a collision; at equal distance the smaller of the two points' data —
// x, y, z, intensity, colour in that order — stays, so the result depends only on the set of
// points offered, never on their order or on how the offers are spread over threads), and the
// cutting into tiles with the scan statistics of what is stored. Tiles with no point are not
// emitted (readers treat a missing tile as empty).
// Memory: 32 bytes per cell. Thread-safety: Offer may be called from any number of threads at
// once (each cell has a one-byte lock); Set from one thread at a time; Emit (const) from any
// number of threads once the offers are done.
#pragma once

#include <cstdint>
#include <vector>

#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {

class CellBand {
 public:
  // REQUIRES: first_column and first_row are multiples of the tile size used by Emit.
  CellBand(std::uint32_t first_column, std::uint32_t width, std::uint32_t first_row,
           std::uint32_t height, bool colour);

  std::uint32_t first_column() const { return first_column_; }
  std::uint32_t first_row() const { return first_row_; }
  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }

  // Structured input: the cell's point. REQUIRES: the cell inside the band.
  void Set(std::uint32_t column, std::uint32_t row, const std::int64_t q[3],
           std::uint16_t intensity, const std::uint8_t* rgb);
  // Binned input: keeps whichever of the cell's point and this one is nearer the origin (see
  // above for ties). Returns true when the cell already held a point (a collision). Safe to
  // call concurrently with other Offers. REQUIRES: the cell inside the band.
  bool Offer(std::uint32_t column, std::uint32_t row, const std::int64_t q[3],
             std::uint16_t intensity, const std::uint8_t* rgb);

  // Appends the tiles of columns [column_begin, column_end) (tile-aligned, inside the band; all
  // rows of the band) to `tiles` and their points to `stats` (points, bounding boxes in the
  // scanner frame and in the world frame of `pose`, intensity range). kBadInput when the points
  // of one tile lie too far apart for 32-bit offsets at `quantum`.
  Status Emit(std::uint32_t column_begin, std::uint32_t column_end, std::uint32_t scan_id,
              std::uint32_t tile_size, double quantum, const std::array<double, 16>& pose,
              ScanStats& stats, std::vector<PointTile>& tiles) const;

 private:
  std::size_t Index(std::uint32_t column, std::uint32_t row) const {
    return std::size_t{column - first_column_} * height_ + (row - first_row_);
  }

  std::uint32_t first_column_, width_, first_row_, height_;
  bool colour_;
  std::vector<std::int64_t> q_;  // 3 per cell
  std::vector<std::uint16_t> intensity_;
  std::vector<std::uint8_t> rgb_, occupied_;
};

}  // namespace asbuilt
