#include "engine/ingest/unstructured_ingest.hpp"

#include <oneapi/tbb/blocked_range.h>
#include <oneapi/tbb/enumerable_thread_specific.h>
#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <limits>
#include <memory>

#include "engine/ingest/band_sink.hpp"
#include "engine/ingest/cell_band.hpp"
#include "engine/ingest/cloud_frame.hpp"
#include "engine/ingest/fast_direction.hpp"
#include "engine/ingest/indexed_ingest.hpp"
#include "engine/ingest/scan_stats.hpp"
#include "engine/ingest/spill_file.hpp"
#include "index/angular_grid.hpp"
#include "index/tile_grid.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

constexpr std::uint64_t kCellBytes = 32;   // CellBand's memory per cell
constexpr std::uint32_t kMaxGroups = 256;  // spill files open at once

Status Interrupted(const CloudIngestSettings& settings) {
  return Status::Cancelled(settings.name +
                           ": interrupted; rerun the same command to ingest this file again "
                           "from its start");
}

// A thread's share of the first pass.
struct FirstPassPart {
  ExtentPart extent;
  float intensity_max = 0;
  std::uint64_t input_points = 0, dropped = 0;
};

void Scaled(const std::int64_t* q, double quantum, double* out) {
  for (int k = 0; k < 3; ++k)
    out[k] = static_cast<double>(q[k]) * quantum;
}

// Emits the bands of columns [c0, c1) of `band` in order through `sink`: the tiles of several
// bands are cut and encoded at once (parallel stage), committed one band at a time in column
// order (serial stage), the scan published with the band that ends at column `columns`.
Status EmitBands(const CellBand& band, std::uint32_t c0, std::uint32_t c1, std::uint32_t columns,
                 const CloudIngestSettings& settings, ScanInfo& scan, ScanStats& stats,
                 const std::function<void(ScanInfo&)>& finish, BandSink& sink,
                 tbb::task_arena& arena, const std::atomic<bool>* cancel) {
  struct Encoded {
    std::uint32_t b0 = 0, b1 = 0;
    ScanStats stats;
    EncodedBand band;
    Status status;
  };
  const std::uint32_t tile = settings.tile_size;
  std::uint32_t next = c0;
  Status failure;                   // written by the last stage only
  std::atomic<bool> failed{false};  // read by the first
  std::uint32_t committed = c0;     // the bands [c0, committed) are committed (last stage)
  arena.execute([&] {
    tbb::parallel_pipeline(
        2 * std::size_t{std::max(1u, settings.threads)} + 1,
        tbb::make_filter<void, std::shared_ptr<Encoded>>(
            tbb::filter_mode::serial_in_order,
            [&](tbb::flow_control& control) -> std::shared_ptr<Encoded> {
              if (next >= c1 || failed.load() || (cancel && cancel->load())) {
                control.stop();
                return nullptr;
              }
              auto item = std::make_shared<Encoded>();
              item->b0 = next;
              item->b1 = std::min(c1, next + tile);
              next = item->b1;
              return item;
            }) &
            tbb::make_filter<std::shared_ptr<Encoded>, std::shared_ptr<Encoded>>(
                tbb::filter_mode::parallel,
                [&](std::shared_ptr<Encoded> item) {
                  std::vector<PointTile> tiles;
                  item->status = band.Emit(item->b0, item->b1, scan.id, tile, settings.quantum,
                                           scan.pose, item->stats, tiles)
                                     .WithContext(settings.name);
                  if (!item->status.ok()) return item;
                  auto encoded = EncodeBand(tiles, settings.zstd_level);
                  if (encoded.ok())
                    item->band = std::move(encoded).value();
                  else
                    item->status = encoded.status();
                  return item;
                }) &
            tbb::make_filter<std::shared_ptr<Encoded>, void>(
                tbb::filter_mode::serial_in_order, [&](std::shared_ptr<Encoded> item) {
                  if (!failure.ok()) return;
                  failure = item->status;
                  if (failure.ok()) {
                    MergeStats(stats, item->stats);
                    const bool last = item->b1 == columns;
                    if (last) finish(scan);
                    failure = sink.Commit(std::move(item->band), last ? &scan : nullptr);
                    if (failure.ok()) committed = item->b1;
                  }
                  if (!failure.ok()) failed = true;
                }));
  });
  if (!failure.ok()) return failure;
  // A cancel seen after the first stage had handed out the last bands interrupts nothing: they
  // were finished and committed (the scan published with the last one).
  if (cancel && cancel->load() && committed < c1) return Interrupted(settings);
  return Status::Ok();
}

Result<CloudIngestResult> IngestBinned(PointReader& reader, const CloudIngestSettings& settings,
                                       const CloudFrame& frame, ScanInfo scan, BandSink& sink,
                                       ProgressReporter* reporter,
                                       const std::atomic<bool>* cancel) {
  CloudIngestResult result;
  const CloudHeader& header = reader.header();
  PassOptions pass;
  pass.threads = settings.threads;
  pass.chunk_bytes = std::clamp<std::uint64_t>(settings.memory_bytes / 64, 256u << 10, 8u << 20);
  pass.cancel = cancel;
  ByteProgress bytes{reporter};
  const double quantum = settings.quantum;
  tbb::task_arena arena(static_cast<int>(std::max(1u, settings.threads)));

  // ---- pass 1: the directions' extent, the intensity range (each thread its own part; merging
  // counts, minima and maxima gives the same extent whatever the split)
  tbb::enumerable_thread_specific<FirstPassPart> parts;
  auto parallel_extent = [&](PointBatch& b) -> Status {
    ASBUILT_RETURN_IF_ERROR(QuantiseBatch(b, frame, quantum, settings.name));
    FirstPassPart& part = parts.local();
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (!b.valid[i]) continue;
      ++part.input_points;
      if (!part.extent.Add(&b.q[3 * i], quantum)) {
        ++part.dropped;
        continue;
      }
      part.intensity_max = std::max(part.intensity_max, b.intensity[i]);
    }
    return Status::Ok();
  };
  auto serial_progress = [&](PointBatch& b) -> Status {
    bytes.To(b.end_offset, 0);
    return Status::Ok();
  };
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, parallel_extent, serial_progress));
  if (cancel && cancel->load()) return Interrupted(settings);
  AngularExtent extent;
  float intensity_max = 0;
  ExtentPart merged;
  for (const FirstPassPart& part : parts) {
    merged.Merge(part.extent);
    intensity_max = std::max(intensity_max, part.intensity_max);
    result.input_points += part.input_points;
    result.dropped += part.dropped;
  }
  merged.Finish(extent);
  parts.clear();
  if (extent.count() == 0)
    return Status::BadInput(settings.name + ": holds no points" +
                            (result.dropped ? " away from the origin" : ""));
  float scale = 1.0f;
  if (header.intensity_is_float && intensity_max > 1.0f)
    scale = intensity_max <= 255.0f     ? 1.0f / 255.0f
            : intensity_max <= 65535.0f ? 1.0f / 65535.0f
                                        : 1.0f;

  auto fitted = FitAngularGrid(extent, settings.resolution, settings.tile_size);
  if (!fitted.ok()) return fitted.status().WithContext(settings.name);
  const AngularGrid grid = *fitted;
  if (auto tiles = TileGrid::Create(grid.columns(), grid.rows(), settings.tile_size, grid.wraps());
      !tiles.ok())
    return tiles.status().WithContext(settings.name);
  const std::uint32_t columns = grid.columns(), rows = grid.rows(), tile = settings.tile_size;
  // Half the budget for the grid (chunks in flight are clamped to 8 MiB each, the writer queue
  // takes an eighth, the spill buffers another), less what the reader itself holds.
  const std::uint64_t resident = std::min(reader.resident_bytes(), settings.memory_bytes / 2);
  const std::uint64_t budget = settings.memory_bytes / 2 - resident;
  const std::uint64_t band_bytes = std::uint64_t{tile} * rows * kCellBytes;
  if (band_bytes > budget)
    return Status::InvalidArgument(
        settings.name + ": a band of " + std::to_string(tile) + " columns x " +
        std::to_string(rows) + " rows needs more than the grid's share of --memory (half" +
        (resident ? ", less the reader's " + std::to_string(resident >> 20) + " MiB"
                  : std::string()) +
        "); raise it, use a smaller --tile or a coarser --resolution");
  const std::uint32_t bands = (columns + tile - 1) / tile;
  const auto bands_per_group =
      static_cast<std::uint32_t>(std::min<std::uint64_t>(bands, budget / band_bytes));
  const std::uint32_t groups = (bands + bands_per_group - 1) / bands_per_group;
  if (groups > kMaxGroups)
    return Status::InvalidArgument(settings.name + ": a grid of " + std::to_string(columns) +
                                   " x " + std::to_string(rows) +
                                   " cells needs more spill files than allowed; raise --memory or "
                                   "use a coarser --resolution");
  const std::uint32_t group_columns = bands_per_group * tile;

  // ---- pass 2: each point's cell; the points go straight into the grid when it fits (offers
  // from all threads at once: the nearest-wins rule does not depend on their order), otherwise
  // into their group's spill file (records grouped in the parallel stage, written in the serial
  // one)
  ASBUILT_RETURN_IF_ERROR(reader.Rewind());
  std::optional<SpillDir> spill_dir;
  std::vector<std::unique_ptr<SpillFile>> spills;
  if (groups > 1) {
    spill_dir.emplace(settings.spill_dir);
    ASBUILT_RETURN_IF_ERROR(spill_dir->Create());
    const std::size_t buffer =
        std::clamp<std::uint64_t>(settings.memory_bytes / 8 / groups, 64u << 10, 1u << 20);
    for (std::uint32_t g = 0; g < groups; ++g) {
      spills.push_back(std::make_unique<SpillFile>());
      ASBUILT_RETURN_IF_ERROR(
          spills.back()->Open(spill_dir->path() + "/group-" + std::to_string(g) + ".bin", buffer));
    }
  }
  std::unique_ptr<CellBand> first_band;  // the whole grid, when it fits
  if (groups == 1) first_band = std::make_unique<CellBand>(0, columns, 0, rows, scan.has_colour);
  std::atomic<std::uint64_t> collisions{0}, clamped{0};
  const std::uint8_t no_colour[3] = {0, 0, 0};
  const FastCells cells(grid);
  constexpr std::uint32_t kNone = 0xFFFFFFFFu;
  auto parallel_cells = [&](PointBatch& b) -> Status {
    ASBUILT_RETURN_IF_ERROR(QuantiseBatch(b, frame, quantum, settings.name));
    const std::size_t n = b.size();
    b.cells.assign(groups > 1 ? 2 * n : 0, kNone);  // spilling: column, row per point
    std::uint64_t local_collisions = 0, local_clamped = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (!b.valid[i]) continue;
      const std::int64_t* q = &b.q[3 * i];
      if (q[0] == 0 && q[1] == 0 && q[2] == 0) continue;  // at the origin: dropped in pass 1
      double p[3];
      Scaled(q, quantum, p);
      const auto cell = cells.CellOf(p[0], p[1], p[2]);
      if (!cell)
        return Status::BadInput(settings.name +
                                ": a point outside the extent of the first pass (did the file "
                                "change while it was read?)");
      if (groups == 1) {
        const std::uint16_t intensity = StoredIntensity(b.intensity[i], scale, local_clamped);
        const std::uint8_t* rgb = scan.has_colour ? &b.rgb[3 * i] : no_colour;
        local_collisions += first_band->Offer(cell->column, cell->row, q, intensity, rgb);
      } else {
        b.cells[2 * i] = cell->column;
        b.cells[2 * i + 1] = cell->row;
      }
    }
    if (groups > 1) {
      // Counting sort of the records by group.
      b.record_offsets.assign(groups + 1, 0);
      for (std::size_t i = 0; i < n; ++i)
        if (b.cells[2 * i] != kNone) ++b.record_offsets[b.cells[2 * i] / group_columns + 1];
      for (std::uint32_t g = 0; g < groups; ++g)
        b.record_offsets[g + 1] += b.record_offsets[g];
      b.records.resize(b.record_offsets[groups] * kSpillRecord);
      std::vector<std::size_t> at(b.record_offsets.begin(), b.record_offsets.end() - 1);
      for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t column = b.cells[2 * i];
        if (column == kNone) continue;
        const std::uint16_t intensity = StoredIntensity(b.intensity[i], scale, local_clamped);
        const std::uint8_t* rgb = scan.has_colour ? &b.rgb[3 * i] : no_colour;
        SpillFile::Encode(&b.records[kSpillRecord * at[column / group_columns]++], column,
                          b.cells[2 * i + 1], &b.q[3 * i], intensity, rgb);
      }
    }
    collisions += local_collisions;
    clamped += local_clamped;
    return Status::Ok();
  };
  auto serial_cells = [&](PointBatch& b) -> Status {
    if (groups > 1)
      for (std::uint32_t g = 0; g < groups; ++g)
        ASBUILT_RETURN_IF_ERROR(
            spills[g]->AppendRecords(b.records.data() + kSpillRecord * b.record_offsets[g],
                                     b.record_offsets[g + 1] - b.record_offsets[g]));
    bytes.To(reader.data_bytes() + b.end_offset, b.size());
    return Status::Ok();
  };
  bytes.Start(reader.data_bytes());
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, parallel_cells, serial_cells));
  if (cancel && cancel->load()) return Interrupted(settings);

  // ---- emit, group by group (a group's spill file placed in parallel), bands in parallel
  ScanStats stats;
  auto finish = [&](ScanInfo& s) {
    stats.collisions = collisions.load();
    stats.no_return = std::uint64_t{columns} * rows - stats.points;
    s.stats = stats;
    s.columns = columns;
    s.rows = rows;
    s.structured = false;
    s.azimuth_wraps = grid.wraps();
    const Direction centre = grid.CentreOf({0, 0});
    s.azimuth_start = centre.azimuth;
    s.azimuth_step = grid.azimuth_step();
    s.zenith_start = centre.zenith;
    s.zenith_step = grid.zenith_step();
  };
  for (std::uint32_t g = 0; g < groups; ++g) {
    const std::uint32_t c0 = g * group_columns, c1 = std::min(columns, c0 + group_columns);
    std::unique_ptr<CellBand> band = std::move(first_band);
    if (groups > 1) {
      band = std::make_unique<CellBand>(c0, c1 - c0, 0, rows, scan.has_colour);
      ASBUILT_RETURN_IF_ERROR(
          spills[g]->ForEachBlock(1u << 16, [&](const std::uint8_t* records, std::size_t count) {
            arena.execute([&] {
              tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 4096),
                                [&](const tbb::blocked_range<std::size_t>& range) {
                                  std::uint64_t local = 0;
                                  for (std::size_t i = range.begin(); i < range.end(); ++i) {
                                    const std::uint8_t* r = records + kSpillRecord * i;
                                    std::uint32_t column, row;
                                    std::int64_t q[3];
                                    std::uint16_t intensity;
                                    SpillFile::Decode(r, column, row, q, intensity);
                                    local += band->Offer(column, row, q, intensity, r + 34);
                                  }
                                  collisions += local;
                                });
            });
            return Status::Ok();
          }));
      spills[g].reset();  // its file is no longer needed; the directory goes at the end
    }
    ASBUILT_RETURN_IF_ERROR(
        EmitBands(*band, c0, c1, columns, settings, scan, stats, finish, sink, arena, cancel));
  }
  result.scan = scan;
  result.points = stats.points;
  result.clamped_intensity = clamped.load();
  return result;
}

Result<CloudIngestResult> IngestOrganized(PointReader& reader, const CloudIngestSettings& settings,
                                          const CloudFrame& frame, ScanInfo scan, BandSink& sink,
                                          ProgressReporter* reporter,
                                          const std::atomic<bool>* cancel) {
  CloudIngestResult result;
  const CloudHeader& header = reader.header();
  const std::uint32_t width = header.width, height = header.height, tile = settings.tile_size;
  scan.columns = width;
  scan.rows = height;
  scan.structured = true;
  if (auto grid = TileGrid::Create(width, height, tile, false); !grid.ok())
    return Status::BadInput(settings.name + ": " + grid.status().message());
  if (std::uint64_t{width} * height > (1ull << 31))
    return Status::BadInput(settings.name + ": organized cloud of " + std::to_string(width) +
                            " x " + std::to_string(height) + " points is too large");
  if (std::uint64_t{tile} * width * kCellBytes > settings.memory_bytes / 4)
    return Status::InvalidArgument(settings.name + ": a band of " + std::to_string(tile) +
                                   " rows x " + std::to_string(width) +
                                   " columns needs more than a quarter of --memory; raise it or "
                                   "use a smaller --tile");
  PassOptions pass;
  pass.threads = settings.threads;
  pass.chunk_bytes = std::clamp<std::uint64_t>(settings.memory_bytes / 64, 256u << 10, 8u << 20);
  pass.cancel = cancel;
  ByteProgress bytes{reporter};
  ScanStats stats;
  std::uint64_t clamped = 0;
  const std::uint8_t no_colour[3] = {0, 0, 0};
  auto band = std::make_unique<CellBand>(0, width, 0, std::min(tile, height), scan.has_colour);
  auto emit = [&](bool last) -> Status {
    std::vector<PointTile> tiles;
    ASBUILT_RETURN_IF_ERROR(
        band->Emit(0, width, scan.id, tile, settings.quantum, scan.pose, stats, tiles)
            .WithContext(settings.name));
    if (last) scan.stats = stats;
    ASBUILT_RETURN_IF_ERROR(sink.Submit(std::move(tiles), last ? &scan : nullptr));
    const std::uint32_t next = band->first_row() + band->height();
    if (!last)
      band = std::make_unique<CellBand>(0, width, next, std::min(tile, height - next),
                                        scan.has_colour);
    return Status::Ok();
  };
  auto parallel = [&](PointBatch& b) {
    return QuantiseBatch(b, frame, settings.quantum, settings.name);
  };
  auto serial = [&](PointBatch& b) -> Status {
    for (std::size_t i = 0; i < b.size(); ++i) {
      const std::uint64_t index = b.first_index + i;
      const auto row = static_cast<std::uint32_t>(index / width);
      const auto column = static_cast<std::uint32_t>(index % width);
      while (row >= band->first_row() + band->height())
        ASBUILT_RETURN_IF_ERROR(emit(false));
      if (!b.valid[i]) {
        ++stats.no_return;
        continue;
      }
      ++result.input_points;
      band->Set(column, row, &b.q[3 * i], StoredIntensity(b.intensity[i], 1.0f, clamped),
                scan.has_colour ? &b.rgb[3 * i] : no_colour);
    }
    bytes.To(b.end_offset, b.size());
    return Status::Ok();
  };
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, parallel, serial));
  if (cancel && cancel->load()) return Interrupted(settings);
  ASBUILT_RETURN_IF_ERROR(emit(true));
  result.scan = scan;
  result.points = stats.points;
  result.clamped_intensity = clamped;
  return result;
}

}  // namespace

Result<CloudIngestResult> IngestPointCloud(PointReader& reader, const CloudIngestSettings& settings,
                                           SourceProgress& progress, std::uint32_t scan_id,
                                           bool reserve_scan_id, TileWriter& writer,
                                           ProgressReporter* reporter,
                                           const std::atomic<bool>* cancel) {
  const CloudHeader& header = reader.header();
  // Structured scans keep their pose (an --origin would move the lattice's centre away from the
  // scanner that recorded it).
  const CloudFrame frame = CloudFrame::For(header, header.indexed ? std::nullopt : settings.origin);
  ScanInfo scan;
  scan.id = scan_id;
  scan.name = settings.scan_name;
  scan.source = progress.path;
  scan.tile_size = settings.tile_size;
  scan.has_colour = header.has_colour;
  scan.pose = frame.pose;
  scan.source_name = settings.source_name;
  scan.images = settings.images;
  tbb::task_arena arena(static_cast<int>(std::max(1u, settings.threads)));
  BandSinkSettings sink_settings;
  sink_settings.zstd_level = settings.zstd_level;
  sink_settings.index_in_file = settings.index_in_file;
  sink_settings.last_in_file = settings.last_in_file;
  BandSink sink(sink_settings, progress, scan_id, reserve_scan_id, writer, arena);
  Result<CloudIngestResult> result = Status::Internal("no ingest path");
  if (header.indexed) {
    IndexedIngestSettings indexed{settings.quantum,      settings.tile_size, settings.threads,
                                  settings.memory_bytes, settings.name,      settings.spill_dir};
    auto done = IngestIndexed(reader, indexed, frame, scan, sink, reporter, cancel);
    if (done.ok()) {
      CloudIngestResult r;
      r.scan = done->scan;
      r.points = done->scan.stats.points;
      r.input_points = done->input_points;
      r.clamped_intensity = done->clamped_intensity;
      r.placement = done->placement;
      result = r;
    } else {
      result = done.status();
    }
  } else if (header.organized) {
    result = IngestOrganized(reader, settings, frame, scan, sink, reporter, cancel);
  } else {
    result = IngestBinned(reader, settings, frame, scan, sink, reporter, cancel);
  }
  if (Status flushed = writer.Flush(); !flushed.ok()) return flushed;
  return result;
}

}  // namespace asbuilt
