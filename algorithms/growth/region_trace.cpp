#include "algorithms/growth/region_trace.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <string>

namespace asbuilt {
namespace {

constexpr std::uint32_t kMaxBlocks = 1024;  // a side of the mask

}  // namespace

RegionTrace::RegionTrace(std::uint32_t columns, std::uint32_t rows)
    : columns_(columns), rows_(rows) {
  block_ = std::max<std::uint32_t>(1, (std::max(columns, rows) + kMaxBlocks - 1) / kMaxBlocks);
  block_cols_ = (columns + block_ - 1) / block_;
  block_rows_ = (rows + block_ - 1) / block_;
  mask_.assign(std::size_t{block_cols_} * block_rows_, 0);
}

void RegionTrace::Apply(const GrowthStep& step) {
  if (step.restart) {
    std::fill(mask_.begin(), mask_.end(), 0);
    row_lo_ = UINT32_MAX;
    row_hi_ = 0;
  }
  for (const CellCoord& cell : step.cells) {
    if (cell.column >= columns_ || cell.row >= rows_) {
      ++outside_;
      continue;
    }
    const std::uint32_t v = cell.row / block_;
    mask_[std::size_t{v} * block_cols_ + cell.column / block_] = 1;
    row_lo_ = std::min(row_lo_, v);
    row_hi_ = std::max(row_hi_, v);
  }
  type_ = step.type;
  points_ = step.members;
  final_ = step.final;
}

nlohmann::json RegionTrace::Json() const {
  nlohmann::json runs = nlohmann::json::array();
  for (std::uint32_t v = row_lo_; v <= row_hi_ && row_lo_ != UINT32_MAX; ++v) {
    const std::uint8_t* row = mask_.data() + std::size_t{v} * block_cols_;
    nlohmann::json line = nlohmann::json::array({v});
    for (std::uint32_t u = 0; u < block_cols_;) {
      if (!row[u]) {
        ++u;
        continue;
      }
      const std::uint32_t from = u;
      while (u < block_cols_ && row[u])
        ++u;
      line.push_back(from);
      line.push_back(u);
    }
    if (line.size() > 1) runs.push_back(std::move(line));
  }
  return {{"type", std::string(PrimitiveTypeName(type_))},
          {"points", points_},
          {"final", final_},
          {"block", block_},
          {"columns", columns_},
          {"rows", rows_},
          {"runs", std::move(runs)}};
}

}  // namespace asbuilt
