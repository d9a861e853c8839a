#include "engine/ingest/pipeline/binned_sink.hpp"

#include <algorithm>

#include "engine/ingest/pipeline/scan_stats.hpp"

namespace asbuilt {
namespace {

constexpr std::uint64_t kCellBytes = 32;     // CellBand's memory per cell
constexpr std::uint64_t kStackedBytes = 48;  // and per stacked point (each plus its attributes)
static_assert(sizeof(StackedPoint) == kStackedBytes);
constexpr std::uint32_t kNone = 0xFFFFFFFFu;
constexpr std::uint8_t kNoColour[3] = {0, 0, 0};

}  // namespace

BinnedSink::BinnedSink(const BandSinkSettings& settings, ScanInfo scan, const AngularGrid& grid,
                       const BinnedLayout& layout, const CloudFrame& frame, ScanWriter& writer,
                       tbb::task_arena& arena, const std::atomic<bool>* cancel,
                       ProgressReporter* reporter)
    : BandSink(settings, std::move(scan), ScanStats{}, writer, arena, cancel),
      grid_(grid),
      cells_(grid),
      layout_(layout),
      frame_(frame),
      bytes_{reporter} {
  bytes_.Start(layout_.data_offset, layout_.data_bytes);
}

Status BinnedSink::Plan() {
  const std::uint32_t columns = scan_.columns, rows = scan_.rows;
  const std::uint32_t tile = settings_.cut.tile_size;
  // A band's cells and, at most, each of its points stacked (the cloud's points spread over the
  // columns as on average).
  const std::uint64_t band_points =
      (layout_.points * tile + columns - 1) / std::max<std::uint32_t>(columns, 1);
  const std::uint64_t a = attribute_bytes();
  const std::uint64_t band_bytes =
      std::uint64_t{tile} * rows * (kCellBytes + a) + band_points * (kStackedBytes + a);
  if (band_bytes > layout_.budget)
    return Status::InvalidArgument(
        settings_.name + ": a band of " + std::to_string(tile) + " columns x " +
        std::to_string(rows) + " rows needs more than the grid's share of --memory (half" +
        (layout_.budget < layout_.memory_bytes / 2
             ? ", less the reader's " +
                   std::to_string((layout_.memory_bytes / 2 - layout_.budget) >> 20) + " MiB"
             : std::string()) +
        "); raise it, use a smaller --tile or a coarser --resolution");
  ASBUILT_ASSIGN_OR_RETURN(
      SpillGroups groups,
      SpillGroups::Plan(columns, rows, tile, band_bytes, layout_.budget, settings_.name, " needs",
                        "raise --memory or use a coarser --resolution"));
  if (groups.groups() == 1) {
    whole_ = std::make_shared<CellBand>(0, columns, 0, rows, scan_.has_colour, a);
    return Status::Ok();
  }
  spill_.emplace(std::move(groups));
  return spill_->Open(layout_.spill_dir, layout_.memory_bytes, a);
}

Status BinnedSink::Decode(PointBatch& b) {
  const double quantum = settings_.cut.quantum;
  ASBUILT_RETURN_IF_ERROR(QuantiseBatch(b, frame_, quantum, settings_.name));
  const std::size_t n = b.size();
  b.cells.assign(spill_ ? 2 * n : 0, kNone);  // spilling: column, row per point
  std::uint64_t local_clamped = 0, local_invalid = 0, local_at_origin = 0;
  const std::size_t a = attribute_bytes();
  StackedRun stacked;
  for (std::size_t i = 0; i < n; ++i) {
    if (!b.valid[i]) {
      ++local_invalid;
      continue;
    }
    const std::int64_t* q = &b.q[3 * i];
    if (q[0] == 0 && q[1] == 0 && q[2] == 0) {  // at the origin: no direction to bin it by
      ++local_at_origin;
      continue;
    }
    const auto cell =
        cells_.CellOf(static_cast<double>(q[0]) * quantum, static_cast<double>(q[1]) * quantum,
                      static_cast<double>(q[2]) * quantum);
    if (!cell)
      return Status::BadInput(settings_.name +
                              ": a point outside the extent of the first pass (did the file "
                              "change while it was read?)");
    if (spill_) {
      b.cells[2 * i] = cell->column;
      b.cells[2 * i + 1] = cell->row;
      continue;
    }
    const std::uint16_t intensity =
        StoredIntensity(b.intensity[i], layout_.intensity_scale, local_clamped);
    const std::uint8_t* rgb = scan_.has_colour ? &b.rgb[3 * i] : kNoColour;
    whole_->Offer(cell->column, cell->row, q, intensity, rgb, a ? &b.attributes[a * i] : nullptr,
                  stacked);
  }
  if (spill_) GroupRecords(b, local_clamped);
  if (whole_) whole_->AddStacked(std::move(stacked));
  clamped_ += local_clamped;
  records_ += n;
  invalid_ += local_invalid;
  at_origin_ += local_at_origin;
  return Status::Ok();
}

void BinnedSink::GroupRecords(PointBatch& b, std::uint64_t& clamped) const {
  // Counting sort of the records by group.
  const std::size_t n = b.size();
  const std::uint32_t groups = spill_->groups();
  b.record_offsets.assign(groups + 1, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (b.cells[2 * i] != kNone) ++b.record_offsets[spill_->GroupOf(b.cells[2 * i]) + 1];
  for (std::uint32_t g = 0; g < groups; ++g)
    b.record_offsets[g + 1] += b.record_offsets[g];
  const std::size_t a = attribute_bytes(), record = kSpillRecord + a;
  b.records.resize(b.record_offsets[groups] * record);
  std::vector<std::size_t> at(b.record_offsets.begin(), b.record_offsets.end() - 1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t column = b.cells[2 * i];
    if (column == kNone) continue;
    const std::uint16_t intensity =
        StoredIntensity(b.intensity[i], layout_.intensity_scale, clamped);
    const std::uint8_t* rgb = scan_.has_colour ? &b.rgb[3 * i] : kNoColour;
    SpillFile::Encode(&b.records[record * at[spill_->GroupOf(column)]++], column,
                      b.cells[2 * i + 1], &b.q[3 * i], intensity, rgb,
                      a ? &b.attributes[a * i] : nullptr, a);
  }
}

Status BinnedSink::Place(PointBatch& b, std::vector<BandUnit>& /*closed*/) {
  if (spill_)
    for (std::uint32_t g = 0; g < spill_->groups(); ++g)
      ASBUILT_RETURN_IF_ERROR(spill_->file(g).AppendRecords(
          b.records.data() + (kSpillRecord + attribute_bytes()) * b.record_offsets[g],
          b.record_offsets[g + 1] - b.record_offsets[g]));
  bytes_.To(b.end_offset, b.size());
  return Status::Ok();
}

Status BinnedSink::Emit() {
  if (!spill_) return EmitColumns(std::exchange(whole_, nullptr), 0, scan_.columns);
  for (std::uint32_t g = 0; g < spill_->groups(); ++g) {
    const std::uint32_t first = spill_->FirstColumn(g), end = spill_->EndColumn(g);
    auto band = std::make_shared<CellBand>(first, end - first, 0, scan_.rows, scan_.has_colour,
                                           attribute_bytes());
    ASBUILT_RETURN_IF_ERROR(spill_->Place(g, *band, arena_));
    ASBUILT_RETURN_IF_ERROR(EmitColumns(std::move(band), first, end));
  }
  return Status::Ok();
}

void BinnedSink::Complete(ScanInfo& scan) {
  scan.stats.records = records_.load();
  AddInvalid(scan.stats, settings_.invalid_reason, invalid_.load());
  AddInvalid(scan.stats, "at the scanner position (no direction)", at_origin_.load());
}

}  // namespace asbuilt
