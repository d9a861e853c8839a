// PlyRangeGrid: the lattice of a Stanford range image, a PLY file whose header declares
// `obj_info num_cols C` and `obj_info num_rows R` and an `element range_grid` of C × R items, each
// a list of the indices of the vertices measured in that grid cell (the Stanford 3D Scanning
// Repository's range scans; the layout the Stanford `plytools` / zipper range-grid reader uses).
//
// Owns: collecting the items into each vertex's cell and checking them — the item count against
// C × R, every index inside the vertex element, no vertex in two cells, every vertex in one. Item
// k (in file order) is grid cell column k mod C of row ⌊k / C⌋ counted from the bottom (the
// grid's y grows with its rows in the Stanford scans), so a scan's row R − 1 − ⌊k / C⌋, row 0
// being the top of a scan as everywhere else. Errors are kBadInput naming the file and the line
// (ascii) or byte (binary).
// Thread-safety: a PlyRangeGrid is built by one thread; Fill is const and may run on any number.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/ingest/formats/point_reader.hpp"
#include "storage/status.hpp"

namespace asbuilt {

class PlyRangeGrid {
 public:
  // `element_line`: the header line declaring the range_grid element; `items`: its count.
  static Result<PlyRangeGrid> Create(const std::string& name, std::uint64_t element_line,
                                     std::uint64_t items, std::optional<std::uint64_t> columns,
                                     std::optional<std::uint64_t> rows, std::uint64_t vertices);
  // The vertex indices of item `item`, found at `where` ("line N" or "byte B").
  Status Add(std::uint64_t item, const std::vector<double>& indices, const std::string& where);
  // After the last item: every vertex has a cell.
  Status Finish() const;

  std::uint32_t columns() const { return columns_; }
  std::uint32_t rows() const { return rows_; }
  // Each point of a batch of `count` vertices from vertex `first`: its grid column and row.
  void Fill(std::uint64_t first, std::size_t count, PointBatch& out) const;

 private:
  static constexpr std::uint32_t kNone = 0xffffffffu;
  std::string name_;
  std::uint64_t element_line_ = 0;
  std::uint32_t columns_ = 0, rows_ = 0;
  std::vector<std::uint32_t> cell_;  // per vertex: row-major cell of the scan's grid, or kNone
};

}  // namespace asbuilt
