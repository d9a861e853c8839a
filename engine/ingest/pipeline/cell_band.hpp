// CellBand: a rectangle of a scan's grid cells and the points they hold, until it is cut into
// tiles (band_cutter.hpp).
//
// Owns: the open cells (quantised scanner-frame coordinates, 16-bit intensity, colour, the
// attribute record of formats/point_attributes.hpp when the scan has one, occupied)
// of the columns [first_column, first_column + width) × rows [first_row, first_row + height),
// stored column by column (a band of columns is contiguous, and scanner-ordered input fills it
// sequentially); the points stacked behind a cell's point (binned clouds whose points share a
// direction cell, an indexed scan's other returns); and the nearest-first rule: the point nearer
// the origin is the cell's lattice point, the others are stacked behind it, nearest first; at
// equal distance the smaller of the points' data — x, y, z, intensity, colour, attributes —
// comes first, so the result depends only on the set of points offered, never on their order or
// on how the offers are spread over threads. No point offered is ever dropped.
// Memory: 32 bytes per cell (30 with colour, 27 without) and 48 per stacked point, plus the
// attribute record's A bytes for each.
// Thread-safety: Offer and AddStacked may be called from any number of threads at once (each cell
// has a one-byte lock, the stacked list a mutex); Set and SetRun from one thread at a time; the
// const members from any number of threads once every point is offered.
#pragma once

#include <cstdint>
#include <mutex>
#include <span>
#include <vector>

namespace asbuilt {

// A point stored behind its cell's nearer point.
struct StackedPoint {
  std::uint32_t column = 0, row = 0;
  std::int64_t q[3] = {0, 0, 0};
  std::uint16_t intensity = 0;
  std::uint8_t rgb[3] = {0, 0, 0};
  std::uint32_t attributes = 0;  // its record's index among the band's stacked records
};

// What Offer stacks on one thread, handed to the band with AddStacked.
struct StackedRun {
  std::vector<StackedPoint> points;
  std::vector<std::uint8_t> attributes;  // a record per point (StackedPoint::attributes)
};

class CellBand {
 public:
  // REQUIRES: first_column and first_row are multiples of the tile size it is cut with.
  CellBand(std::uint32_t first_column, std::uint32_t width, std::uint32_t first_row,
           std::uint32_t height, bool colour, std::uint32_t attribute_bytes = 0);

  std::uint32_t first_column() const { return first_column_; }
  std::uint32_t first_row() const { return first_row_; }
  std::uint32_t width() const { return width_; }
  std::uint32_t height() const { return height_; }
  std::uint32_t end_column() const { return first_column_ + width_; }
  std::uint32_t end_row() const { return first_row_ + height_; }
  bool colour() const { return colour_; }
  std::uint32_t attribute_bytes() const { return attribute_bytes_; }

  // Structured input: the cell's point (`attributes`: its record, read when the band has them).
  // REQUIRES: the cell inside the band.
  void Set(std::uint32_t column, std::uint32_t row, const std::int64_t q[3],
           std::uint16_t intensity, const std::uint8_t* rgb,
           const std::uint8_t* attributes = nullptr);
  // Structured input in column-major order: `n` consecutive cells from (column, row) on, their
  // points as consecutive arrays (`rgb` 3 per point, read when the band has colour); a cell whose
  // `occupied` is 0 stays empty. REQUIRES: all n cells inside the band.
  void SetRun(std::uint32_t column, std::uint32_t row, std::size_t n, const std::int64_t* q,
              const std::uint16_t* intensity, const std::uint8_t* rgb, const std::uint8_t* occupied,
              const std::uint8_t* attributes = nullptr);
  // Binned input: whichever of the cell's point and this one is nearer the origin (see above for
  // ties) stays the cell's point; the other is appended to `stacked` (the caller's, to be handed
  // over with AddStacked). Returns true when the cell already held a point. Safe to call
  // concurrently with other Offers. REQUIRES: the cell inside the band.
  bool Offer(std::uint32_t column, std::uint32_t row, const std::int64_t q[3],
             std::uint16_t intensity, const std::uint8_t* rgb, const std::uint8_t* attributes,
             StackedRun& stacked);
  // Takes over points that Offer stacked. Thread-safe.
  void AddStacked(StackedRun&& stacked);
  std::size_t stacked_count() const { return stacked_.size(); }
  // The stacked points of the tile whose first cell is (first_column, first_row), `tile` cells
  // on a side, in the order a point tile stores them: its rows, then columns, then nearest
  // first. The first call sorts them (once, whatever the thread). REQUIRES: every Offer and
  // AddStacked done; every call with the same `tile`.
  std::span<const StackedPoint> StackedIn(std::uint32_t first_column, std::uint32_t first_row,
                                          std::uint32_t tile) const;

  // The cells, by Index(column, row): for cutting into tiles.
  std::size_t Index(std::uint32_t column, std::uint32_t row) const {
    return std::size_t{column - first_column_} * height_ + (row - first_row_);
  }
  bool occupied(std::size_t cell) const { return occupied_[cell] != 0; }
  const std::int64_t* q(std::size_t cell) const { return &q_[3 * cell]; }
  std::uint16_t intensity(std::size_t cell) const { return intensity_[cell]; }
  const std::uint8_t* rgb(std::size_t cell) const { return &rgb_[3 * cell]; }  // with colour
  // With attributes: the cell's record, and a stacked point's.
  const std::uint8_t* attributes(std::size_t cell) const {
    return attributes_.data() + std::size_t{attribute_bytes_} * cell;
  }
  const std::uint8_t* attributes(const StackedPoint& p) const {
    return stacked_attributes_.data() + std::size_t{attribute_bytes_} * p.attributes;
  }

 private:
  std::uint32_t first_column_, width_, first_row_, height_;
  bool colour_;
  std::uint32_t attribute_bytes_;
  std::vector<std::int64_t> q_;  // 3 per cell
  std::vector<std::uint16_t> intensity_;
  std::vector<std::uint8_t> rgb_, occupied_, attributes_;
  mutable std::mutex stacked_mutex_;
  mutable std::vector<StackedPoint> stacked_;
  std::vector<std::uint8_t> stacked_attributes_;  // by StackedPoint::attributes
  mutable bool stacked_sorted_ = false;
};

}  // namespace asbuilt
