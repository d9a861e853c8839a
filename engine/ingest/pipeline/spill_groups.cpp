#include "engine/ingest/pipeline/spill_groups.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/parallel_for.h>

#include <algorithm>
#include <atomic>

namespace asbuilt {

Result<SpillGroups> SpillGroups::Plan(std::uint32_t columns, std::uint32_t rows, std::uint32_t tile,
                                      std::uint64_t band_bytes, std::uint64_t budget,
                                      const std::string& name, const std::string& needs,
                                      const std::string& advice) {
  SpillGroups plan;
  plan.columns_ = columns;
  const std::uint32_t bands = (columns + tile - 1) / tile;
  const auto bands_per_group =
      static_cast<std::uint32_t>(std::min<std::uint64_t>(bands, budget / band_bytes));
  plan.groups_ = (bands + bands_per_group - 1) / bands_per_group;
  if (plan.groups_ > kMaxGroups)
    return Status::InvalidArgument(name + ": a grid of " + std::to_string(columns) + " x " +
                                   std::to_string(rows) + " cells" + needs +
                                   " more spill files than allowed; " + advice);
  plan.group_columns_ = bands_per_group * tile;
  return plan;
}

std::uint32_t SpillGroups::EndColumn(std::uint32_t g) const {
  return std::min(columns_, FirstColumn(g) + group_columns_);
}

Status SpillGroups::Open(const std::string& dir, std::uint64_t memory_bytes,
                         std::size_t attribute_bytes) {
  dir_ = std::make_unique<SpillDir>(dir);
  ASBUILT_RETURN_IF_ERROR(dir_->Create());
  const std::size_t buffer =
      std::clamp<std::uint64_t>(memory_bytes / 8 / groups_, 64u << 10, 1u << 20);
  for (std::uint32_t g = 0; g < groups_; ++g) {
    files_.push_back(std::make_unique<SpillFile>());
    ASBUILT_RETURN_IF_ERROR(files_.back()->Open(
        dir_->path() + "/group-" + std::to_string(g) + ".bin", buffer, attribute_bytes));
  }
  return Status::Ok();
}

Status SpillGroups::Place(std::uint32_t g, CellBand& band, tbb::task_arena& arena) {
  // Offers commute (nearest wins, ties by the points' data), so any split gives the same band.
  const std::size_t record_bytes = files_[g]->record_bytes();
  const bool attributes = band.attribute_bytes() > 0;
  ASBUILT_RETURN_IF_ERROR(files_[g]->ForEachBlock(1u << 16, [&](const std::uint8_t* records,
                                                                std::size_t count) {
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 4096),
                        [&](const tbb::blocked_range<std::size_t>& range) {
                          StackedRun stacked;
                          for (std::size_t i = range.begin(); i < range.end(); ++i) {
                            const std::uint8_t* r = records + record_bytes * i;
                            std::uint32_t column, row;
                            std::int64_t q[3];
                            std::uint16_t intensity;
                            SpillFile::Decode(r, column, row, q, intensity);
                            band.Offer(column, row, q, intensity, SpillFile::Colour(r),
                                       attributes ? SpillFile::Attributes(r) : nullptr, stacked);
                          }
                          band.AddStacked(std::move(stacked));
                        });
    });
    return Status::Ok();
  }));
  files_[g].reset();  // its file is no longer needed; the directory goes at the end
  return Status::Ok();
}

}  // namespace asbuilt
