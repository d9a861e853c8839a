#include "engine/ingest/pipeline/lattice_ingest.hpp"

#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <cstdio>

#include "engine/ingest/pipeline/pinhole_estimate.hpp"
#include "engine/ingest/pipeline/reader_pass.hpp"
#include "engine/run/first_error.hpp"
#include "index/tile_grid.hpp"

namespace asbuilt {
namespace {

constexpr std::uint64_t kCellBytes = 32;  // CellBand's memory per cell

}  // namespace

LatticeIngest::LatticeIngest(ScanJob job)
    : job_(std::move(job)), budget_(job_.settings.memory_bytes / 4) {
  const CloudHeader& header = job_.reader.header();
  job_.scan.columns = header.width;
  job_.scan.rows = header.height;
  job_.scan.structured = true;
}

Status LatticeIngest::BandTooLarge(bool columns) const {
  const std::uint32_t tile = job_.settings.tile_size;
  const std::string across =
      columns ? std::to_string(tile) + " columns x " + std::to_string(job_.scan.rows) + " rows"
              : std::to_string(tile) + " rows x " + std::to_string(job_.scan.columns) + " columns";
  return Status::InvalidArgument(job_.settings.name + ": a band of " + across +
                                 " needs more than a quarter of --memory; raise it or use a "
                                 "smaller --tile");
}

Status LatticeIngest::CheckLattice() const {
  const CloudHeader& header = job_.reader.header();
  const std::uint32_t width = job_.scan.columns, height = job_.scan.rows,
                      tile = job_.settings.tile_size;
  if (auto grid = TileGrid::Create(width, height, tile, false); !grid.ok()) {
    const std::string where = header.line
                                  ? job_.settings.name + ": line " + std::to_string(header.line)
                                  : job_.settings.name;
    return Status::BadInput(where + ": a lattice of " + std::to_string(width) + " x " +
                            std::to_string(height) + " cells: " + grid.status().message());
  }
  if (header.lattice == Lattice::kRowMajor && std::uint64_t{width} * height > (1ull << 31))
    return Status::BadInput(job_.settings.name + ": organized cloud of " + std::to_string(width) +
                            " x " + std::to_string(height) + " points is too large");
  if (header.lattice == Lattice::kColumnMajor &&
      std::uint64_t{tile} * height * kCellBytes > budget_)
    return BandTooLarge(true);
  if (header.lattice == Lattice::kRowMajor && std::uint64_t{tile} * width * kCellBytes > budget_)
    return BandTooLarge(false);
  return Status::Ok();
}

Status LatticeIngest::FirstPass(const std::function<void(const PointBatch&)>& visit) {
  PointReader& reader = job_.reader;
  ByteProgress bytes{job_.reporter};
  bytes.Start(reader);
  const PassOptions pass =
      PassOptions::ForBudget(job_.settings.threads, job_.settings.memory_bytes, job_.cancel);
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, nullptr, [&](PointBatch& b) -> Status {
    visit(b);
    bytes.To(b.end_offset, 0);
    return Status::Ok();
  }));
  if (CancelRequested(job_.cancel)) return ScanInterrupted(job_.settings.name);
  return reader.Rewind();
}

Status LatticeIngest::FindOrder(bool need_scale, CellOrder& order) {
  // Only the index fields, unless the intensity's maximum is wanted too.
  PointReader& reader = job_.reader;
  const bool indices_only = !need_scale && reader.SetIndicesOnly(true);
  const std::uint32_t tile = job_.settings.tile_size;
  std::uint32_t column_band = 0, row_band = 0;
  const Status passed = FirstPass([&](const PointBatch& b) {
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (!b.valid[i]) continue;
      const std::uint32_t c = b.grid_column[i] / tile, r = b.grid_row[i] / tile;
      order.by_columns = order.by_columns && c >= column_band;
      order.by_rows = order.by_rows && r >= row_band;
      column_band = std::max(column_band, c);
      row_band = std::max(row_band, r);
      if (need_scale) order.intensity_max = std::max(order.intensity_max, b.intensity[i]);
    }
  });
  if (indices_only) reader.SetIndicesOnly(false);
  return passed;
}

Status LatticeIngest::FindCamera(LatticeLayout& layout) {
  if (job_.reporter) job_.reporter->SetTotal(2 * job_.reader.data_bytes());
  const std::uint32_t width = job_.scan.columns;
  PinholeEstimate estimate(width, job_.scan.rows);
  ASBUILT_RETURN_IF_ERROR(FirstPass([&](const PointBatch& b) {
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (!b.valid[i]) continue;
      const std::uint64_t index = b.first_index + i;
      double s[3];
      job_.frame.ToScanner(&b.xyz[3 * i], s);
      estimate.Add(static_cast<std::uint32_t>(index % width),
                   static_cast<std::uint32_t>(index / width), s);
    }
  }));
  std::string why;
  const auto fit = estimate.Finish(&why);
  if (!fit) {
    camera_note_ = "an organized cloud no pinhole camera fits (" + why +
                   "): images, views, picks and meshes need the directions of its cells";
    return Status::Ok();
  }
  layout.camera = fit->camera;
  job_.frame.Turn(fit->axes);
  job_.scan.pose = job_.frame.pose;
  char text[200];
  std::snprintf(text, sizeof text,
                "a camera's picture: pinhole fx %.2f fy %.2f px, principal point (%.2f, %.2f), "
                "%.3f px RMS; its scanner frame is the camera's turned z-up (x the optical axis)",
                fit->camera.fx, fit->camera.fy, fit->camera.cx, fit->camera.cy, fit->camera.rms);
  camera_note_ = text;
  return Status::Ok();
}

Status LatticeIngest::PlanIndexed(LatticeLayout& layout) {
  const CloudHeader& header = job_.reader.header();
  const std::uint32_t width = job_.scan.columns, height = job_.scan.rows,
                      tile = job_.settings.tile_size;
  // A cell's memory, with the attribute record the scan's points carry.
  const std::uint64_t cell_bytes = kCellBytes + header.attributes.record_bytes();
  const std::uint64_t column_band_bytes = std::uint64_t{tile} * height * cell_bytes;
  const std::uint64_t row_band_bytes = std::uint64_t{tile} * width * cell_bytes;
  const bool whole = std::uint64_t{width} * height * cell_bytes <= budget_;
  const bool need_scale = header.has_intensity && header.intensity_is_float;
  const std::uint64_t passes = whole && !need_scale ? 1 : 2;
  if (job_.reporter) job_.reporter->SetTotal(passes * job_.reader.data_bytes());
  layout.placement = Placement::kWhole;
  layout.angles = std::uint64_t{width} * 16 <= budget_ / 4;
  if (passes == 2) {
    CellOrder order;
    ASBUILT_RETURN_IF_ERROR(FindOrder(need_scale, order));
    if (need_scale) layout.intensity_scale = FloatIntensityScale(order.intensity_max);
    if (!whole) {
      if (order.by_columns && column_band_bytes <= budget_)
        layout.placement = Placement::kColumnBands;
      else if (order.by_rows && row_band_bytes <= budget_)
        layout.placement = Placement::kRowBands;
      else
        layout.placement = Placement::kSpill;
    }
  }
  if (layout.placement != Placement::kSpill) return Status::Ok();
  if (column_band_bytes > budget_) return BandTooLarge(true);
  ASBUILT_ASSIGN_OR_RETURN(
      SpillGroups groups,
      SpillGroups::Plan(width, height, tile, column_band_bytes, budget_, job_.settings.name,
                        " in this order needs", "raise --memory"));
  layout.spill.emplace(std::move(groups));
  return layout.spill->Open(job_.settings.spill_dir, job_.settings.memory_bytes,
                            header.attributes.record_bytes());
}

Result<ScanIngestResult> LatticeIngest::Run() {
  ASBUILT_RETURN_IF_ERROR(CheckLattice());
  const CloudHeader& header = job_.reader.header();
  LatticeLayout layout;
  layout.order = header.lattice;
  layout.colour_from_first_batch = header.colour_from_first_batch;
  layout.resumable = job_.settings.resumable.has_value();
  layout.data_offset = job_.reader.data_offset();
  layout.data_bytes = job_.reader.data_bytes();
  ScanStats resumed_stats;
  AngleEstimate resumed_angles;
  if (job_.settings.resume) {
    layout.start_column = job_.settings.resume->next_column;
    resumed_stats = job_.settings.resume->stats;
    resumed_angles = job_.settings.resume->angles;
  }
  if (header.lattice == Lattice::kColumnMajor) layout.placement = Placement::kColumnBands;
  if (header.lattice == Lattice::kRowMajor) {
    layout.placement = Placement::kRowBands;
    layout.angles = false;
    ASBUILT_RETURN_IF_ERROR(FindCamera(layout));
  }
  if (header.lattice == Lattice::kIndexed) ASBUILT_RETURN_IF_ERROR(PlanIndexed(layout));
  const Placement placement = layout.placement;

  BandSinkSettings sink_settings;
  // PTX archives have always held the tiles of empty cells; the other lattices leave them out.
  sink_settings.cut = {job_.scan.id,
                       job_.settings.tile_size,
                       job_.settings.quantum,
                       job_.scan.pose,
                       header.lattice == Lattice::kColumnMajor,
                       header.attributes};
  sink_settings.zstd_level = job_.settings.zstd_level;
  sink_settings.threads = job_.settings.threads;
  sink_settings.name = job_.settings.name;
  sink_settings.invalid_reason = job_.reader.header().invalid_reason;
  tbb::task_arena arena(static_cast<int>(std::max(1u, job_.settings.threads)));
  LatticeSink sink(sink_settings, job_.scan, std::move(layout), job_.frame, resumed_stats,
                   resumed_angles, job_.writer, arena, job_.cancel, job_.reporter);
  const PassOptions pass =
      PassOptions::ForBudget(job_.settings.threads, job_.settings.memory_bytes, job_.cancel);
  ASBUILT_RETURN_IF_ERROR(RunPass(job_.reader, pass, sink));
  if (CancelRequested(job_.cancel) && !sink.published()) return ScanInterrupted(job_.settings.name);
  ASBUILT_RETURN_IF_ERROR(sink.Close());
  ScanIngestResult result;
  result.scan = sink.scan();
  result.points = sink.points_committed();
  result.input_points = sink.input_points();
  result.clamped_intensity = sink.clamped_intensity();
  if (header.lattice == Lattice::kIndexed) result.placement = PlacementName(placement);
  result.camera_note = camera_note_;
  return result;
}

}  // namespace asbuilt
