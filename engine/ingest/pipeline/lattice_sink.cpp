#include "engine/ingest/pipeline/lattice_sink.hpp"

#include <algorithm>

#include "engine/ingest/pipeline/scan_stats.hpp"
#include "engine/run/first_error.hpp"
#include "index/projection.hpp"

namespace asbuilt {
namespace {

constexpr std::uint8_t kNoColour[3] = {0, 0, 0};

}  // namespace

const char* PlacementName(Placement placement) {
  switch (placement) {
    case Placement::kWhole:
      return "whole grid";
    case Placement::kColumnBands:
      return "column bands";
    case Placement::kRowBands:
      return "row bands";
    case Placement::kSpill:
      return "spilled";
  }
  return "";
}

LatticeSink::LatticeSink(const BandSinkSettings& settings, ScanInfo scan, LatticeLayout layout,
                         const CloudFrame& frame, const ScanStats& resumed_stats,
                         const AngleEstimate& resumed_angles, ScanWriter& writer,
                         tbb::task_arena& arena, const std::atomic<bool>* cancel,
                         ProgressReporter* reporter)
    : BandSink(settings, std::move(scan), resumed_stats, writer, arena, cancel),
      layout_(std::move(layout)),
      frame_(frame),
      bytes_{reporter},
      angles_(layout_.start_column, resumed_angles, layout_.angles) {
  bytes_.Start(layout_.data_offset, layout_.data_bytes);
  // A scan whose colour its first batch decides gets its first band then.
  if (!layout_.colour_from_first_batch && layout_.placement != Placement::kSpill)
    open_ = BandAt(layout_.start_column);
}

std::uint32_t LatticeSink::Extent() const {
  return layout_.placement == Placement::kRowBands ? scan_.rows : scan_.columns;
}

std::uint32_t LatticeSink::OpenFirst() const {
  return layout_.placement == Placement::kRowBands ? open_->first_row() : open_->first_column();
}

std::shared_ptr<CellBand> LatticeSink::BandAt(std::uint32_t first) const {
  const std::uint32_t tile = settings_.cut.tile_size, width = scan_.columns, height = scan_.rows;
  const bool colour = scan_.has_colour;
  const std::uint32_t a = attribute_bytes();
  switch (layout_.placement) {
    case Placement::kWhole:
      return std::make_shared<CellBand>(0, width, 0, height, colour, a);
    case Placement::kColumnBands:
      return std::make_shared<CellBand>(first, std::min(tile, width - first), 0, height, colour, a);
    case Placement::kRowBands:
      return std::make_shared<CellBand>(0, width, first, std::min(tile, height - first), colour, a);
    case Placement::kSpill:
      break;
  }
  return nullptr;
}

const std::uint8_t* LatticeSink::Colour(const PointBatch& batch, std::size_t i) const {
  return scan_.has_colour ? &batch.rgb[3 * i] : kNoColour;
}

const std::uint8_t* LatticeSink::Attributes(const PointBatch& batch, std::size_t i) const {
  const std::size_t a = attribute_bytes();
  return a ? &batch.attributes[a * i] : nullptr;
}

Status LatticeSink::Decode(PointBatch& batch) {
  ASBUILT_RETURN_IF_ERROR(QuantiseBatch(batch, frame_, settings_.cut.quantum, settings_.name));
  StoreIntensities(batch, layout_.intensity_scale);
  // A PTX stream can be of any size and its memory is budgeted by bands: its batches give their
  // input coordinates and intensities back once quantised, so a batch waiting to be placed holds
  // what the band takes from it (about 30 bytes a point), not twice that.
  if (layout_.order == Lattice::kColumnMajor) {
    std::vector<double>().swap(batch.xyz);
    std::vector<float>().swap(batch.intensity);
  }
  return Status::Ok();
}

Status LatticeSink::Place(PointBatch& batch, std::vector<BandUnit>& closed) {
  if (layout_.colour_from_first_batch) {
    layout_.colour_from_first_batch = false;
    scan_.has_colour = batch.with_colour > 0;
    open_ = BandAt(layout_.start_column);
  }
  clamped_ += batch.clamped;
  ASBUILT_RETURN_IF_ERROR(layout_.order == Lattice::kIndexed ? PlaceIndexed(batch, closed)
                                                             : PlaceInOrder(batch, closed));
  bytes_.To(batch.end_offset, batch.size());
  return Status::Ok();
}

Status LatticeSink::PlaceInOrder(const PointBatch& batch, std::vector<BandUnit>& closed) {
  const std::size_t n = batch.size();
  std::uint64_t index = batch.first_index;
  if (layout_.order == Lattice::kRowMajor) {
    const std::uint32_t width = scan_.columns;
    for (std::size_t i = 0; i < n; ++i, ++index) {
      if (!open_) return Status::Internal(settings_.name + ": points past the lattice");
      if (batch.valid[i]) {
        ++input_points_;
        const auto column = static_cast<std::uint32_t>(index % width);
        const auto row = static_cast<std::uint32_t>(index / width);
        open_->Set(column, row, &batch.q[3 * i], batch.levels[i], Colour(batch, i),
                   Attributes(batch, i));
      }
      if (index + 1 == std::uint64_t{open_->end_row()} * width) CloseOpen(&batch, closed);
    }
    return Status::Ok();
  }
  // Column-major: consecutive points fill consecutive cells of a band of columns, copied a run
  // at a time; the nominal angles sample every 8th row of each column.
  const std::uint32_t rows = scan_.rows;
  for (std::size_t i = 0; i < n;) {
    if (!open_) return Status::Internal(settings_.name + ": points past the lattice");
    const std::uint64_t band_end = std::uint64_t{open_->end_column()} * rows;
    const auto run = static_cast<std::size_t>(std::min<std::uint64_t>(n - i, band_end - index));
    auto column = static_cast<std::uint32_t>(index / rows);
    auto row = static_cast<std::uint32_t>(index % rows);
    open_->SetRun(column, row, run, &batch.q[3 * i], &batch.levels[i],
                  scan_.has_colour ? &batch.rgb[3 * i] : nullptr, &batch.valid[i],
                  Attributes(batch, i));
    for (std::size_t k = i; k < i + run; ++column, row = 0) {
      const std::size_t in_column = std::min<std::size_t>(i + run - k, rows - row);
      const std::uint32_t step = NominalAngles::kRowSampling;
      for (std::uint32_t r = (row + step - 1) / step * step; r < row + in_column; r += step) {
        const std::size_t at = k + (r - row);
        if (batch.valid[at]) angles_.Add(column, r, &batch.q[3 * at]);
      }
      k += in_column;
    }
    for (std::size_t k = i; k < i + run; ++k)
      input_points_ += batch.valid[k];
    i += run;
    index += run;
    if (index == band_end) CloseOpen(&batch, closed);
  }
  return Status::Ok();
}

Status LatticeSink::PlaceIndexed(const PointBatch& batch, std::vector<BandUnit>& closed) {
  const std::uint32_t tile = settings_.cut.tile_size;
  records_ += batch.size();
  for (std::size_t i = 0; i < batch.size(); ++i) {
    if (!batch.valid[i]) continue;
    ++input_points_;
    const std::uint32_t column = batch.grid_column[i], row = batch.grid_row[i];
    const std::int64_t* q = &batch.q[3 * i];
    if (layout_.placement == Placement::kSpill) {
      angles_.Add(column, row, q);
      ASBUILT_RETURN_IF_ERROR(
          layout_.spill->file(layout_.spill->GroupOf(column))
              .Append(column, row, q, batch.levels[i], Colour(batch, i), Attributes(batch, i)));
      continue;
    }
    if (layout_.placement != Placement::kWhole) {
      const std::uint32_t at = layout_.placement == Placement::kRowBands ? row : column;
      if (at < OpenFirst())
        return Status::BadInput(settings_.name +
                                ": the cells came in another order than in the first pass (did "
                                "the file change while it was read?)");
      while (at >= OpenFirst() + tile)
        CloseOpen(nullptr, closed);
    }
    angles_.Add(column, row, q);
    StackedRun stacked;
    if (open_->Offer(column, row, q, batch.levels[i], Colour(batch, i), Attributes(batch, i),
                     stacked))
      open_->AddStacked(std::move(stacked));
  }
  return Status::Ok();
}

void LatticeSink::CloseOpen(const PointBatch* batch, std::vector<BandUnit>& closed) {
  BandUnit unit = BandUnit::Of(open_, open_->first_column(), open_->end_column());
  if (layout_.placement == Placement::kColumnBands) angles_.Fold(open_->end_column());
  if (batch && layout_.order == Lattice::kColumnMajor) unit.line = batch->first_line;
  if (layout_.resumable && batch)
    unit.mark =
        ResumeMark{batch->end_offset, batch->end_line, open_->end_column(), scan_.has_colour, {},
                   angles_.folded()};
  closed.push_back(std::move(unit));
  const std::uint32_t next =
      layout_.placement == Placement::kRowBands ? open_->end_row() : open_->end_column();
  open_ = next < Extent() ? BandAt(next) : nullptr;
}

Status LatticeSink::Close() {
  switch (layout_.placement) {
    case Placement::kWhole:
      if (open_) return EmitColumns(std::exchange(open_, nullptr), 0, scan_.columns);
      return Status::Ok();
    case Placement::kColumnBands:
    case Placement::kRowBands:
      // Bands no point reached (or an indexed scan's last open one), each committed in order.
      while (open_) {
        if (CancelRequested(cancel_)) return Interrupted();
        std::vector<BandUnit> closed;
        CloseOpen(nullptr, closed);
        ASBUILT_RETURN_IF_ERROR(FinishAndCommit(std::move(closed.front())));
      }
      return Status::Ok();
    case Placement::kSpill: {
      SpillGroups& spill = *layout_.spill;
      for (std::uint32_t g = 0; g < spill.groups(); ++g) {
        const std::uint32_t first = spill.FirstColumn(g), end = spill.EndColumn(g);
        auto band = std::make_shared<CellBand>(first, end - first, 0, scan_.rows, scan_.has_colour,
                                               attribute_bytes());
        ASBUILT_RETURN_IF_ERROR(spill.Place(g, *band, arena_));
        ASBUILT_RETURN_IF_ERROR(EmitColumns(std::move(band), first, end));
      }
      return Status::Ok();
    }
  }
  return Status::Ok();
}

void LatticeSink::Complete(ScanInfo& scan) {
  // The last band is committed after the last Place: nothing changes the angles any more.
  ScanStats& stats = scan.stats;
  if (layout_.order == Lattice::kIndexed) {
    // Every record names its cell; those that are points are all stored (stacked where a cell
    // has several).
    stats.records = records_;
    AddInvalid(stats, settings_.invalid_reason, records_ - input_points_);
  } else {
    // One record per cell, in order: a cell without a point is the record of a missing return.
    stats.records = stats.points + stats.no_return;
    AddInvalid(stats, settings_.invalid_reason, stats.no_return);
  }
  angles_.Fold(scan.columns);
  if (layout_.angles) angles_.Finish(scan);
  if (layout_.camera) {
    // A camera's picture is a lattice of its pixels' rays: the one images and picks work in.
    const auto lattice = ScanLattice::Pinhole(scan.columns, scan.rows, *layout_.camera);
    if (lattice.ok()) {
      scan.camera = layout_.camera;
      scan.azimuth_start = lattice->azimuth_start();
      scan.azimuth_step = lattice->azimuth_step();
      scan.zenith_start = lattice->zenith_start();
      scan.zenith_step = lattice->zenith_step();
    }
  }
}

}  // namespace asbuilt
