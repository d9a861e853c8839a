// SpillGroups: the points of a grid too large for memory, spilled to one file per group of whole
// tile-column bands and placed back group by group (the binned path and the indexed E57 path in
// an order that streams neither by columns nor by rows).
//
// Owns: the sizing (as many bands per group as fit the budget, at most 256 groups: files open at
// once), the spill directory and files (spill_file.hpp; the directory is emptied when opened and
// removed with its content afterwards), and placing a group's records into its band.
// Thread-safety: one thread at a time, but Place spreads the offers over a task arena.
#pragma once

#include <oneapi/tbb/task_arena.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/ingest/pipeline/cell_band.hpp"
#include "engine/ingest/sources/spill_file.hpp"

namespace asbuilt {

class SpillGroups {
 public:
  static constexpr std::uint32_t kMaxGroups = 256;

  // Groups of bands of `tile` columns (each `band_bytes` of cells) that fit `budget` each.
  // kInvalidArgument "<name>: a grid of C x R cells<needs>...; <advice>" beyond kMaxGroups.
  // REQUIRES: band_bytes <= budget.
  static Result<SpillGroups> Plan(std::uint32_t columns, std::uint32_t rows, std::uint32_t tile,
                                  std::uint64_t band_bytes, std::uint64_t budget,
                                  const std::string& name, const std::string& needs,
                                  const std::string& advice);

  std::uint32_t groups() const { return groups_; }
  std::uint32_t group_columns() const { return group_columns_; }
  std::uint32_t GroupOf(std::uint32_t column) const { return column / group_columns_; }
  // Columns [first, end) of group g.
  std::uint32_t FirstColumn(std::uint32_t g) const { return g * group_columns_; }
  std::uint32_t EndColumn(std::uint32_t g) const;

  // Creates the spill directory `dir` and one file per group, buffered from a budget of
  // `memory_bytes` / 8 for all; records carry `attribute_bytes` of attributes.
  Status Open(const std::string& dir, std::uint64_t memory_bytes, std::size_t attribute_bytes = 0);
  SpillFile& file(std::uint32_t g) { return *files_[g]; }
  // Offers the records of group g into `band` from the threads of `arena`, then drops its file;
  // a point that finds its cell taken is stacked behind the nearer (cell_band.hpp).
  Status Place(std::uint32_t g, CellBand& band, tbb::task_arena& arena);

 private:
  SpillGroups() = default;
  std::uint32_t columns_ = 0, groups_ = 1, group_columns_ = 0;
  std::unique_ptr<SpillDir> dir_;  // not movable itself
  std::vector<std::unique_ptr<SpillFile>> files_;
};

}  // namespace asbuilt
