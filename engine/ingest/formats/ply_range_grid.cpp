#include "engine/ingest/formats/ply_range_grid.hpp"

#include <cmath>

#include "engine/ingest/sources/text_numbers.hpp"

namespace asbuilt {
namespace {

std::string IndexText(double index) {
  return index == std::floor(index) && std::abs(index) < 1e18
             ? std::to_string(static_cast<std::int64_t>(index))
             : std::to_string(index);
}

}  // namespace

Result<PlyRangeGrid> PlyRangeGrid::Create(const std::string& name, std::uint64_t element_line,
                                          std::uint64_t items, std::optional<std::uint64_t> columns,
                                          std::optional<std::uint64_t> rows,
                                          std::uint64_t vertices) {
  if (!columns || !rows || *columns == 0 || *rows == 0)
    return LineError(name, element_line,
                     "a 'range_grid' element needs 'obj_info num_cols' and 'obj_info num_rows' "
                     "(positive) in the header");
  if (*columns > 0xffffffu || *rows > 0xffffffu || *columns * *rows >= kNone)
    return LineError(name, element_line,
                     "a range grid of " + std::to_string(*columns) + " x " + std::to_string(*rows) +
                         " cells is larger than a scan grid may be");
  if (items != *columns * *rows)
    return LineError(name, element_line,
                     "the 'range_grid' element has " + std::to_string(items) +
                         " items, but num_cols x num_rows = " + std::to_string(*columns) + " x " +
                         std::to_string(*rows) + " = " + std::to_string(*columns * *rows));
  if (vertices >= kNone) return LineError(name, element_line, "too many vertices for a range grid");
  PlyRangeGrid grid;
  grid.name_ = name;
  grid.element_line_ = element_line;
  grid.columns_ = static_cast<std::uint32_t>(*columns);
  grid.rows_ = static_cast<std::uint32_t>(*rows);
  grid.cell_.assign(vertices, kNone);
  return grid;
}

Status PlyRangeGrid::Add(std::uint64_t item, const std::vector<double>& indices,
                         const std::string& where) {
  const std::uint64_t column = item % columns_, row = rows_ - 1 - item / columns_;
  const auto cell = static_cast<std::uint32_t>(row * columns_ + column);
  for (const double index : indices) {
    if (!(index >= 0) || index != std::floor(index) || index >= static_cast<double>(cell_.size()))
      return Status::BadInput(name_ + ": " + where + ": range_grid item " + std::to_string(item) +
                              " names vertex " + IndexText(index) + ", but the file has " +
                              std::to_string(cell_.size()) + " vertices (0 to " +
                              std::to_string(cell_.size()) + " - 1)");
    std::uint32_t& of = cell_[static_cast<std::size_t>(index)];
    if (of != kNone)
      return Status::BadInput(name_ + ": " + where + ": range_grid item " + std::to_string(item) +
                              " names vertex " + IndexText(index) +
                              ", which an earlier item already placed");
    of = cell;
  }
  return Status::Ok();
}

Status PlyRangeGrid::Finish() const {
  for (std::size_t v = 0; v < cell_.size(); ++v)
    if (cell_[v] == kNone)
      return LineError(name_, element_line_,
                       "vertex " + std::to_string(v) + " is in no item of the 'range_grid'");
  return Status::Ok();
}

void PlyRangeGrid::Fill(std::uint64_t first, std::size_t count, PointBatch& out) const {
  out.grid_column.resize(count);
  out.grid_row.resize(count);
  for (std::size_t i = 0; i < count; ++i) {
    const std::uint32_t cell = cell_[static_cast<std::size_t>(first + i)];
    out.grid_column[i] = cell % columns_;
    out.grid_row[i] = cell / columns_;
  }
}

}  // namespace asbuilt
