#include "engine/ingest/pipeline/binned_ingest.hpp"

#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>

#include "engine/ingest/pipeline/binned_sink.hpp"
#include "engine/ingest/pipeline/fast_direction.hpp"
#include "engine/ingest/pipeline/reader_pass.hpp"
#include "engine/run/first_error.hpp"
#include "index/tile_grid.hpp"

namespace asbuilt {
namespace {

// A thread's share of the first pass.
struct ExtentShare {
  ExtentPart extent;
  float intensity_max = 0;
  std::uint64_t input_points = 0, dropped = 0;
  bool has_box = false;
  std::array<std::int64_t, 6> box{};  // quanta
};

}  // namespace

BinnedIngest::BinnedIngest(ScanJob job) : job_(std::move(job)) {}

Result<ScanIngestResult> BinnedIngest::Run() {
  AngularExtent extent;
  float intensity_max = 0;
  std::array<double, 6> box{};
  ASBUILT_RETURN_IF_ERROR(MeasureExtent(extent, intensity_max, &box));
  if (const auto centre = FarCloudCentre(box)) {
    // Seen from 0,0,0 a distant cloud is a sliver of directions: bin it around its centre.
    job_.frame = CloudFrame::For(job_.reader.header(), *centre);
    job_.scan.pose = job_.frame.pose;
    result_.recentred = *centre;
    result_.input_points = result_.dropped = 0;
    extent = AngularExtent();
    intensity_max = 0;
    ASBUILT_RETURN_IF_ERROR(job_.reader.Rewind());
    ASBUILT_RETURN_IF_ERROR(MeasureExtent(extent, intensity_max, nullptr));
  }
  ASBUILT_ASSIGN_OR_RETURN(const AngularGrid grid, FitGrid(extent, intensity_max));
  ASBUILT_RETURN_IF_ERROR(Bin(grid));
  return result_;
}

std::optional<std::array<double, 3>> BinnedIngest::FarCloudCentre(
    const std::array<double, 6>& box) const {
  const CloudHeader& header = job_.reader.header();
  if (job_.settings.origin || header.viewpoint) return std::nullopt;  // an origin was given
  double diagonal2 = 0, distance2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double lo = box[static_cast<std::size_t>(k)], hi = box[static_cast<std::size_t>(k + 3)];
    diagonal2 += (hi - lo) * (hi - lo);
    const double outside = lo > 0 ? lo : hi < 0 ? -hi : 0;  // from 0 to the box along axis k
    distance2 += outside * outside;
  }
  if (!(distance2 > 16 * diagonal2)) return std::nullopt;
  return std::array<double, 3>{(box[0] + box[3]) / 2, (box[1] + box[4]) / 2, (box[2] + box[5]) / 2};
}

Status BinnedIngest::MeasureExtent(AngularExtent& extent, float& intensity_max,
                                   std::array<double, 6>* box) {
  // Each thread its own part: merging counts, minima and maxima gives the same extent whatever
  // the split.
  tbb::enumerable_thread_specific<ExtentShare> shares;
  const double quantum = job_.settings.quantum;
  ByteProgress bytes{job_.reporter};
  bytes.Start(job_.reader);
  auto parallel = [&](PointBatch& b) -> Status {
    ASBUILT_RETURN_IF_ERROR(QuantiseBatch(b, job_.frame, quantum, job_.settings.name));
    ExtentShare& share = shares.local();
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (!b.valid[i]) continue;
      ++share.input_points;
      const std::int64_t* q = &b.q[3 * i];
      for (std::size_t k = 0; k < 3; ++k) {
        share.box[k] = share.has_box ? std::min(share.box[k], q[k]) : q[k];
        share.box[k + 3] = share.has_box ? std::max(share.box[k + 3], q[k]) : q[k];
      }
      share.has_box = true;
      if (!share.extent.Add(&b.q[3 * i], quantum)) {
        ++share.dropped;
        continue;
      }
      share.intensity_max = std::max(share.intensity_max, b.intensity[i]);
    }
    return Status::Ok();
  };
  auto serial = [&](PointBatch& b) -> Status {
    bytes.To(b.end_offset, 0);
    return Status::Ok();
  };
  const PassOptions pass =
      PassOptions::ForBudget(job_.settings.threads, job_.settings.memory_bytes, job_.cancel);
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(job_.reader, pass, parallel, serial));
  if (CancelRequested(job_.cancel)) return ScanInterrupted(job_.settings.name);
  ExtentPart merged;
  bool has_box = false;
  std::array<std::int64_t, 6> quanta{};
  for (const ExtentShare& share : shares) {
    if (share.has_box)
      for (std::size_t k = 0; k < 3; ++k) {
        quanta[k] = has_box ? std::min(quanta[k], share.box[k]) : share.box[k];
        quanta[k + 3] = has_box ? std::max(quanta[k + 3], share.box[k + 3]) : share.box[k + 3];
      }
    has_box = has_box || share.has_box;
    merged.Merge(share.extent);
    intensity_max = std::max(intensity_max, share.intensity_max);
    result_.input_points += share.input_points;
    result_.dropped += share.dropped;
  }
  merged.Finish(extent);
  if (box)
    for (std::size_t k = 0; k < 6; ++k)
      (*box)[k] = static_cast<double>(quanta[k]) * quantum;
  if (extent.count() == 0)
    return Status::BadInput(job_.settings.name + ": holds no points" +
                            (result_.dropped ? " away from the origin" : ""));
  return Status::Ok();
}

Result<AngularGrid> BinnedIngest::FitGrid(const AngularExtent& extent, float intensity_max) {
  if (job_.reader.header().intensity_is_float) scale_ = FloatIntensityScale(intensity_max);
  auto fitted = FitAngularGrid(extent, job_.settings.resolution, job_.settings.tile_size);
  if (!fitted.ok()) return fitted.status().WithContext(job_.settings.name);
  const AngularGrid& grid = *fitted;
  if (auto tiles =
          TileGrid::Create(grid.columns(), grid.rows(), job_.settings.tile_size, grid.wraps());
      !tiles.ok())
    return tiles.status().WithContext(job_.settings.name);
  return *fitted;
}

Status BinnedIngest::Bin(const AngularGrid& grid) {
  // The scan record's grid fields.
  job_.scan.columns = grid.columns();
  job_.scan.rows = grid.rows();
  job_.scan.structured = false;
  job_.scan.azimuth_wraps = grid.wraps();
  const Direction centre = grid.CentreOf({0, 0});
  job_.scan.azimuth_start = centre.azimuth;
  job_.scan.azimuth_step = grid.azimuth_step();
  job_.scan.zenith_start = centre.zenith;
  job_.scan.zenith_step = grid.zenith_step();

  BandSinkSettings sink_settings;
  sink_settings.cut = {
      job_.scan.id, job_.settings.tile_size,        job_.settings.quantum, job_.scan.pose,
      false,        job_.reader.header().attributes};
  sink_settings.zstd_level = job_.settings.zstd_level;
  sink_settings.threads = job_.settings.threads;
  sink_settings.name = job_.settings.name;
  sink_settings.invalid_reason = job_.reader.header().invalid_reason;
  BinnedLayout layout;
  layout.intensity_scale = scale_;
  // Half the budget for the grid (chunks in flight are clamped to 8 MiB each, the writer queue
  // takes an eighth, the spill buffers another), less what the reader itself holds.
  const std::uint64_t half = job_.settings.memory_bytes / 2;
  layout.budget = half - std::min(job_.reader.resident_bytes(), half);
  layout.memory_bytes = job_.settings.memory_bytes;
  layout.spill_dir = job_.settings.spill_dir;
  layout.data_offset = job_.reader.data_offset();
  layout.data_bytes = job_.reader.data_bytes();
  layout.points = result_.input_points - result_.dropped;
  tbb::task_arena arena(static_cast<int>(std::max(1u, job_.settings.threads)));
  BinnedSink sink(sink_settings, job_.scan, grid, layout, job_.frame, job_.writer, arena,
                  job_.cancel, job_.reporter);
  ASBUILT_RETURN_IF_ERROR(sink.Plan());

  ASBUILT_RETURN_IF_ERROR(job_.reader.Rewind());
  const PassOptions pass =
      PassOptions::ForBudget(job_.settings.threads, job_.settings.memory_bytes, job_.cancel);
  ASBUILT_RETURN_IF_ERROR(RunPass(job_.reader, pass, sink));
  if (CancelRequested(job_.cancel)) return ScanInterrupted(job_.settings.name);
  ASBUILT_RETURN_IF_ERROR(sink.Emit());
  result_.scan = sink.scan();
  result_.points = sink.points_committed();
  result_.clamped_intensity = sink.clamped_intensity();
  return Status::Ok();
}

}  // namespace asbuilt
