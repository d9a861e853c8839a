#include "engine/ingest/unstructured_ingest.hpp"

#include <oneapi/tbb/parallel_for.h>
#include <oneapi/tbb/task_arena.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <memory>

#include "engine/ingest/band_sink.hpp"
#include "engine/ingest/cell_band.hpp"
#include "engine/ingest/cloud_frame.hpp"
#include "engine/ingest/indexed_ingest.hpp"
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

  // ---- pass 1: the directions' extent, the intensity range
  AngularExtent extent;
  float intensity_max = 0;
  auto parallel_extent = [&](PointBatch& b) -> Status {
    ASBUILT_RETURN_IF_ERROR(QuantiseBatch(b, frame, settings.quantum, true, settings.name));
    for (std::size_t i = 0; i < b.size(); ++i)
      if (b.cells[i] != kNoCell)
        b.cells[i] = AngularExtent::BinOf(b.directions[2 * i], b.directions[2 * i + 1]);
    return Status::Ok();
  };
  auto serial_extent = [&](PointBatch& b) -> Status {
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (!b.valid[i]) continue;
      ++result.input_points;
      if (b.cells[i] == kNoCell) {
        ++result.dropped;
        continue;
      }
      extent.Add(b.cells[i], b.directions[2 * i], b.directions[2 * i + 1]);
      intensity_max = std::max(intensity_max, b.intensity[i]);
    }
    bytes.To(b.end_offset, 0);
    return Status::Ok();
  };
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, parallel_extent, serial_extent));
  if (cancel && cancel->load()) return Interrupted(settings);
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
  const std::uint64_t budget = settings.memory_bytes / 4;
  const std::uint64_t band_bytes = std::uint64_t{tile} * rows * kCellBytes;
  if (band_bytes > budget)
    return Status::InvalidArgument(settings.name + ": a band of " + std::to_string(tile) +
                                   " columns x " + std::to_string(rows) +
                                   " rows needs more than a quarter of --memory; raise it, use a "
                                   "smaller --tile or a coarser --resolution");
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

  // ---- pass 2: each point's cell, into the grid or into its group's spill file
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
  std::uint64_t collisions = 0, clamped = 0;
  const std::uint8_t no_colour[3] = {0, 0, 0};
  auto parallel_cells = [&](PointBatch& b) -> Status {
    ASBUILT_RETURN_IF_ERROR(QuantiseBatch(b, frame, settings.quantum, true, settings.name));
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (b.cells[i] == kNoCell) continue;
      const auto cell = grid.CellOf(b.directions[2 * i], b.directions[2 * i + 1]);
      if (!cell)
        return Status::BadInput(settings.name +
                                ": a point outside the extent of the first pass (did the file "
                                "change while it was read?)");
      b.cells[i] = cell->row * columns + cell->column;
    }
    return Status::Ok();
  };
  auto serial_cells = [&](PointBatch& b) -> Status {
    for (std::size_t i = 0; i < b.size(); ++i) {
      if (b.cells[i] == kNoCell) continue;
      const std::uint32_t column = b.cells[i] % columns, row = b.cells[i] / columns;
      const std::uint16_t intensity = StoredIntensity(b.intensity[i], scale, clamped);
      const std::uint8_t* rgb = scan.has_colour ? &b.rgb[3 * i] : no_colour;
      if (groups == 1) {
        collisions += first_band->Offer(column, row, &b.q[3 * i], intensity, rgb);
        continue;
      }
      ASBUILT_RETURN_IF_ERROR(
          spills[column / group_columns]->Append(column, row, &b.q[3 * i], intensity, rgb));
    }
    bytes.To(reader.data_bytes() + b.end_offset, b.size());
    return Status::Ok();
  };
  bytes.Start(reader.data_bytes());
  ASBUILT_RETURN_IF_ERROR(ForEachBatch(reader, pass, parallel_cells, serial_cells));
  if (cancel && cancel->load()) return Interrupted(settings);

  // ---- emit, group by group, band by band
  ScanStats stats;
  for (std::uint32_t g = 0; g < groups; ++g) {
    const std::uint32_t c0 = g * group_columns, c1 = std::min(columns, c0 + group_columns);
    std::unique_ptr<CellBand> band = std::move(first_band);
    if (groups > 1) {
      band = std::make_unique<CellBand>(c0, c1 - c0, 0, rows, scan.has_colour);
      ASBUILT_RETURN_IF_ERROR(spills[g]->ForEach([&](const std::uint8_t* r) {
        std::uint32_t column, row;
        std::int64_t q[3];
        std::uint16_t intensity;
        SpillFile::Decode(r, column, row, q, intensity);
        collisions += band->Offer(column, row, q, intensity, r + 34);
      }));
      spills[g].reset();  // its file is no longer needed; the directory goes at the end
    }
    for (std::uint32_t b0 = c0; b0 < c1; b0 += tile) {
      if (cancel && cancel->load()) return Interrupted(settings);
      const std::uint32_t b1 = std::min(c1, b0 + tile);
      std::vector<PointTile> tiles;
      ASBUILT_RETURN_IF_ERROR(
          band->Emit(b0, b1, scan.id, tile, settings.quantum, scan.pose, stats, tiles)
              .WithContext(settings.name));
      const bool last = b1 == columns;
      if (last) {
        stats.collisions = collisions;
        stats.no_return = std::uint64_t{columns} * rows - stats.points;
        scan.stats = stats;
        scan.columns = columns;
        scan.rows = rows;
        scan.structured = false;
        scan.azimuth_wraps = grid.wraps();
        const Direction centre = grid.CentreOf({0, 0});
        scan.azimuth_start = centre.azimuth;
        scan.azimuth_step = grid.azimuth_step();
        scan.zenith_start = centre.zenith;
        scan.zenith_step = grid.zenith_step();
      }
      ASBUILT_RETURN_IF_ERROR(sink.Submit(std::move(tiles), last ? &scan : nullptr));
    }
  }
  result.scan = scan;
  result.points = stats.points;
  result.clamped_intensity = clamped;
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
    return QuantiseBatch(b, frame, settings.quantum, false, settings.name);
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
