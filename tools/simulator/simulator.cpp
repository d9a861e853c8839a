#include "tools/simulator/simulator.hpp"

#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <string>

#include "tools/simulator/labels_file.hpp"
#include "tools/simulator/ptx_format.hpp"

namespace asbuilt::sim {
namespace {

constexpr double kDegree = kPi / 180.0;

// A growable byte buffer written through raw pointers (std::string::resize would zero-fill the
// worst-case line space of every column first).
class TextBuffer {
 public:
  void Clear() { size_ = 0; }
  char* Reserve(std::size_t extra) {
    if (size_ + extra > capacity_) {
      const std::size_t capacity = std::max(size_ + extra, 2 * capacity_);
      auto grown = std::make_unique<char[]>(capacity);
      if (size_ > 0) std::memcpy(grown.get(), data_.get(), size_);
      data_ = std::move(grown);
      capacity_ = capacity;
    }
    return data_.get() + size_;
  }
  void Commit(const char* end) { size_ = static_cast<std::size_t>(end - data_.get()); }
  void Append(std::string_view bytes) {
    char* p = Reserve(bytes.size());
    std::memcpy(p, bytes.data(), bytes.size());
    Commit(p + bytes.size());
  }
  std::string_view view() const { return {data_.get(), size_}; }

 private:
  std::unique_ptr<char[]> data_;
  std::size_t size_ = 0, capacity_ = 0;
};

struct BlockJob {
  std::uint32_t station = 0;
  std::uint32_t first_column = 0;
  std::uint32_t end_column = 0;
};

struct BlockWork {
  BlockJob job;
  TextBuffer text;
  std::string label_bytes;
  std::vector<std::int32_t> labels;
  std::vector<GeoSample> geo;  // (columns + 2 halo) × rows, column-major
  BeamCounters counters;
  std::vector<std::uint64_t> object_cells;  // per object, this block's cells labelled with it
};

struct StationContext {
  const Station* station;
  std::uint32_t index;
  StationGrid grid;
  BeamModel model;
};

void RunBlock(const RayCaster& caster, const StationContext& context, std::uint64_t seed,
              bool write_labels, BlockWork& work) {
  const Station& station = *context.station;
  const ScannerSettings& scanner = station.scanner;
  const std::uint32_t rows = scanner.rows, columns = scanner.columns;
  const std::uint32_t c0 = work.job.first_column, c1 = work.job.end_column;
  const std::uint32_t width = c1 - c0;
  const bool wrap = scanner.FullCircle() && columns > 1;
  const bool has_left = c0 > 0 || wrap, has_right = c1 < columns || wrap;
  const std::uint32_t left_column = c0 > 0 ? c0 - 1 : columns - 1;
  const std::uint32_t right_column = c1 < columns ? c1 : 0;

  // Geometry first, for the block and its halo columns: the beam model needs the neighbours.
  work.geo.resize(static_cast<std::size_t>(width + 2) * rows);
  auto cast_column = [&](std::uint32_t slot, std::uint32_t column) {
    GeoSample* out = work.geo.data() + static_cast<std::size_t>(slot) * rows;
    for (std::uint32_t r = 0; r < rows; ++r)
      out[r] = CastBeam(caster, station, context.grid, column, r);
  };
  if (has_left) cast_column(0, left_column);
  for (std::uint32_t k = 0; k < width; ++k)
    cast_column(k + 1, c0 + k);
  if (has_right) cast_column(width + 1, right_column);

  work.text.Clear();
  work.counters = BeamCounters{};
  work.labels.resize(static_cast<std::size_t>(width) * rows);
  if (c0 == 0) work.text.Append(PtxHeader(station));
  const std::size_t no_return_bytes = sizeof kPtxNoReturnLine - 1;
  for (std::uint32_t k = 0; k < width; ++k) {
    const std::uint32_t column = c0 + k;
    CounterRng rng(StreamKey(seed, context.index, column));
    const GeoSample* self_column = work.geo.data() + static_cast<std::size_t>(k + 1) * rows;
    const GeoSample* left = (k > 0 || has_left) ? self_column - rows : nullptr;
    const GeoSample* right = (k + 1 < width || has_right) ? self_column + rows : nullptr;
    char* p = work.text.Reserve(static_cast<std::size_t>(rows) * kPtxMaxLineBytes);
    std::int32_t* labels = work.labels.data() + static_cast<std::size_t>(k) * rows;
    for (std::uint32_t r = 0; r < rows; ++r) {
      const GeoSample* neighbours[4] = {left ? left + r : nullptr, right ? right + r : nullptr,
                                        r > 0 ? self_column + r - 1 : nullptr,
                                        r + 1 < rows ? self_column + r + 1 : nullptr};
      const double column_step = context.grid.ColumnStep(r);
      const double steps[4] = {column_step, column_step, context.grid.RowStep(),
                               context.grid.RowStep()};
      const Measurement m =
          context.model.Measure(self_column[r], neighbours, steps, rng, work.counters);
      labels[r] = m.label;
      if (m.label == kLabelNoReturn) {
        std::memcpy(p, kPtxNoReturnLine, no_return_bytes);
        p += no_return_bytes;
      } else {
        const Vec3 point = m.range * context.grid.ScannerDirection(column, r);
        p = AppendPointLine(p, point.x(), point.y(), point.z(), m.intensity);
      }
    }
    work.text.Commit(p);
  }
  work.object_cells.assign(caster.objects().size(), 0);
  for (std::int32_t label : work.labels) {
    if (label != kLabelNoReturn && (label & kLabelOutlierBit) == 0)
      ++work.object_cells[static_cast<std::size_t>(label & kLabelObjectMask)];
  }
  work.label_bytes.clear();
  if (write_labels) {
    if (c0 == 0) work.label_bytes = LabelsStationHeader(columns, rows);
    AppendLabels(work.label_bytes, work.labels.data(), work.labels.size());
  }
}

// Recycles block buffers between pipeline tokens (taken by the source, given back by the writer).
class WorkPool {
 public:
  explicit WorkPool(std::size_t size) {
    for (std::size_t i = 0; i < size; ++i)
      free_.push_back(std::make_unique<BlockWork>());
  }
  BlockWork* Take() {
    std::lock_guard<std::mutex> lock(mutex_);
    BlockWork* work = free_.back().release();
    free_.pop_back();
    return work;
  }
  void Give(BlockWork* work) {
    std::lock_guard<std::mutex> lock(mutex_);
    free_.emplace_back(work);
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<BlockWork>> free_;
};

}  // namespace

StationGrid::StationGrid(const Station& station)
    : rotation_(station.rotation),
      azimuth_start_(station.scanner.azimuth_start_deg * kDegree),
      azimuth_step_(station.scanner.AzimuthStepRad()),
      zenith_start_(station.scanner.zenith_start_deg * kDegree),
      zenith_step_(station.scanner.ZenithStepRad()) {
  const ScannerSettings& s = station.scanner;
  cos_azimuth_.resize(s.columns);
  sin_azimuth_.resize(s.columns);
  for (std::uint32_t c = 0; c < s.columns; ++c) {
    cos_azimuth_[c] = std::cos(Azimuth(c));
    sin_azimuth_[c] = std::sin(Azimuth(c));
  }
  cos_zenith_.resize(s.rows);
  sin_zenith_.resize(s.rows);
  for (std::uint32_t r = 0; r < s.rows; ++r) {
    cos_zenith_[r] = std::cos(Zenith(r));
    sin_zenith_[r] = std::sin(Zenith(r));
  }
}

double StationGrid::Azimuth(std::uint32_t column) const {
  return azimuth_start_ + (column + 0.5) * azimuth_step_;
}

double StationGrid::Zenith(std::uint32_t row) const {
  return zenith_start_ + (row + 0.5) * zenith_step_;
}

GeoSample CastBeam(const RayCaster& caster, const Station& station, const StationGrid& grid,
                   std::uint32_t column, std::uint32_t row) {
  const Ray ray{station.position, grid.WorldDirection(column, row)};
  CastResult hit;
  GeoSample sample;
  if (caster.Cast(ray, 1e-9, station.scanner.max_range_m, hit) &&
      hit.t >= station.scanner.min_range_m) {
    sample.range = hit.t;
    sample.cos_incidence = static_cast<float>(std::abs(ray.direction.dot(hit.normal)));
    sample.object = hit.object;
  }
  return sample;
}

Result<std::vector<StationStats>> Simulate(const Scene& scene, const std::vector<Station>& stations,
                                           const SimulationOptions& options, ByteSink& ptx,
                                           ByteSink* labels) {
  if (stations.empty()) return Status::InvalidArgument("no stations to simulate");
  std::vector<std::unique_ptr<StationContext>> contexts;
  std::vector<BlockJob> jobs;
  for (std::size_t s = 0; s < stations.size(); ++s) {
    const Station& station = stations[s];
    if (Status status = station.scanner.Validate(); !status.ok())
      return status.WithContext("station " + std::to_string(s) + " (" + station.name + ")");
    contexts.push_back(std::unique_ptr<StationContext>(
        new StationContext{&station, static_cast<std::uint32_t>(s), StationGrid(station),
                           BeamModel(station.scanner, scene.objects)}));
    const std::uint32_t columns = station.scanner.columns;
    const auto per_block = static_cast<std::uint32_t>(
        std::clamp<std::size_t>(options.block_cells / station.scanner.rows, 1, columns));
    for (std::uint32_t c = 0; c < columns; c += per_block)
      jobs.push_back({static_cast<std::uint32_t>(s), c, std::min(columns, c + per_block)});
  }
  const RayCaster caster(scene.objects);
  if (labels != nullptr)
    ASBUILT_RETURN_IF_ERROR(
        labels->Write(LabelsFileHeader(static_cast<std::uint32_t>(stations.size()))));

  const std::size_t tokens =
      options.max_blocks_in_flight > 0
          ? options.max_blocks_in_flight
          : 2 * static_cast<std::size_t>(oneapi::tbb::this_task_arena::max_concurrency()) + 1;
  WorkPool pool(tokens);
  std::vector<StationStats> stats(stations.size());
  Status failure;  // written by the writer stage only, read after the pipeline
  std::atomic<bool> failed{false};
  std::size_t next_job = 0;
  oneapi::tbb::parallel_pipeline(
      tokens, oneapi::tbb::make_filter<void, BlockWork*>(
                  oneapi::tbb::filter_mode::serial_in_order,
                  [&](oneapi::tbb::flow_control& control) -> BlockWork* {
                    // The writer may run concurrently with this stage: it signals through the
                    // atomic.
                    if (next_job >= jobs.size() || failed.load(std::memory_order_acquire)) {
                      control.stop();
                      return nullptr;
                    }
                    BlockWork* work = pool.Take();
                    work->job = jobs[next_job++];
                    return work;
                  }) &
                  oneapi::tbb::make_filter<BlockWork*, BlockWork*>(
                      oneapi::tbb::filter_mode::parallel,
                      [&](BlockWork* work) {
                        RunBlock(caster, *contexts[work->job.station], options.seed,
                                 labels != nullptr, *work);
                        return work;
                      }) &
                  oneapi::tbb::make_filter<BlockWork*, void>(
                      oneapi::tbb::filter_mode::serial_in_order, [&](BlockWork* work) {
                        if (failure.ok()) {
                          Status status = ptx.Write(work->text.view());
                          if (status.ok() && labels != nullptr)
                            status = labels->Write(work->label_bytes);
                          if (!status.ok()) {
                            failure = status;
                            failed.store(true, std::memory_order_release);
                          }
                          StationStats& station_stats = stats[work->job.station];
                          station_stats.cells +=
                              std::uint64_t{work->job.end_column - work->job.first_column} *
                              stations[work->job.station].scanner.rows;
                          station_stats.counters.Add(work->counters);
                          station_stats.object_cells.resize(work->object_cells.size());
                          for (std::size_t k = 0; k < work->object_cells.size(); ++k)
                            station_stats.object_cells[k] += work->object_cells[k];
                          if (options.on_progress) options.on_progress(work->labels.size());
                        }
                        pool.Give(work);
                      }));
  if (!failure.ok()) return failure;
  return stats;
}

}  // namespace asbuilt::sim
