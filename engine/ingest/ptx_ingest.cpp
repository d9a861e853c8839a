#include "engine/ingest/ptx_ingest.hpp"

#include <oneapi/tbb/parallel_pipeline.h>
#include <oneapi/tbb/task_arena.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <mutex>

#include "index/tile_grid.hpp"
#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

// One scan of the file as the pipeline sees it.
struct ScanContext {
  ScanInfo scan;  // id, name, grid, pose (stats are the builder's)
  PtxHeader header;
  std::uint32_t index_in_file = 0;
  std::uint32_t start_column = 0;  // > 0 when resumed mid-scan
  ScanStats resumed_stats;
  AngleEstimate resumed_angles;
  bool resumed = false;
};

// A run of point lines travelling through the pipeline.
struct Chunk {
  std::shared_ptr<const ScanContext> context;
  std::string text;
  std::uint64_t first_line = 0;
  std::uint64_t end_offset = 0, end_line = 0;  // source position after the chunk
  bool file_end = false;                       // no points: marks the file done
  PtxPoints points;
  QuantizedPoints quantized;
  std::unique_ptr<Band> band;  // a finished band, cut into tiles by the encode stage
  ScanInfo band_scan;
  std::vector<PointTile> tiles;
  std::vector<std::vector<std::uint8_t>> blobs;
  bool band_end = false, scan_end = false;
  SourceProgress ledger;  // as of the end of this chunk, when band_end or file_end
  ScanInfo published;     // when scan_end
  bool new_scan = false;  // first band of a scan: also advance next_scan_id
  Status status;
};

std::vector<std::uint8_t> BigEndian32(std::uint32_t value) {
  return {static_cast<std::uint8_t>(value >> 24), static_cast<std::uint8_t>(value >> 16),
          static_cast<std::uint8_t>(value >> 8), static_cast<std::uint8_t>(value)};
}

}  // namespace

Result<PtxIngestResult> IngestPtx(TextSource& source, SourceProgress& progress,
                                  const PtxIngestSettings& settings, std::uint32_t& next_scan_id,
                                  TileWriter& writer, ProgressReporter* reporter,
                                  const std::atomic<bool>* cancel) {
  PtxIngestResult result;
  const std::size_t chunk_bytes =
      std::clamp<std::uint64_t>(settings.memory_bytes / 64, 256u << 10, 8u << 20);
  const std::size_t tokens = 2 * std::size_t{settings.threads} + 2;

  // ---- state of the serial read stage
  std::shared_ptr<const ScanContext> reading;
  std::uint64_t lines_left_in_scan = 0, lines_left_in_band = 0;
  std::uint32_t band_width_columns = 0, scan_index = progress.next_scan_index;
  std::uint32_t column_in_scan = 0;  // first column of the band being read
  bool finished_reading = false;
  Status failure;
  std::mutex failure_mutex;
  auto fail = [&](const Status& status) {
    std::lock_guard lock(failure_mutex);
    if (failure.ok()) failure = status;
  };
  auto failed = [&] {
    std::lock_guard lock(failure_mutex);
    return !failure.ok();
  };

  auto start_scan = [&](const PtxHeader& header, bool resumed) -> Status {
    auto context = std::make_shared<ScanContext>();
    context->header = header;
    context->index_in_file = scan_index;
    ScanInfo& scan = context->scan;
    scan.id = resumed ? progress.scan_id : next_scan_id;
    scan.name = settings.scan_name_stem + "-" + std::to_string(scan_index);
    scan.source = progress.path;
    scan.columns = header.columns;
    scan.rows = header.rows;
    scan.tile_size = settings.tile_size;
    scan.structured = true;
    scan.pose = header.pose;
    auto grid = TileGrid::Create(scan.columns, scan.rows, scan.tile_size, false);
    if (!grid.ok())
      return Status::BadInput(source.path() + ": line " + std::to_string(header.line) + ": " +
                              grid.status().message());
    const std::uint64_t band_bytes = std::uint64_t{settings.tile_size} * scan.rows * 32;
    if (band_bytes > settings.memory_bytes / 4)
      return Status::InvalidArgument(
          source.path() + ": a band of " + std::to_string(settings.tile_size) + " columns x " +
          std::to_string(scan.rows) +
          " rows needs more than a quarter of --memory; raise it or use a smaller --tile");
    if (resumed) {
      // Ids after the resumed scan's must not collide with it.
      next_scan_id = std::max(next_scan_id, progress.scan_id + 1);
      context->resumed = true;
      context->start_column = progress.next_column;
      context->resumed_stats = progress.stats;
      context->resumed_angles = progress.angles;
    } else {
      ++next_scan_id;
    }
    column_in_scan = context->start_column;
    lines_left_in_scan = std::uint64_t{scan.columns - column_in_scan} * scan.rows;
    band_width_columns = std::min(settings.tile_size, scan.columns - column_in_scan);
    lines_left_in_band = std::uint64_t{band_width_columns} * scan.rows;
    reading = std::move(context);
    return Status::Ok();
  };

  if (progress.in_scan) {
    if (Status status = start_scan(progress.header, true); !status.ok()) return status;
  }

  // ---- state of the serial assemble stage
  std::shared_ptr<const ScanContext> assembling;
  std::unique_ptr<LatticeBuilder> builder;
  bool scan_has_colour = false, reserve_scan_id = false;
  SourceProgress ledger = progress;

  auto read_stage = [&](tbb::flow_control& control) -> std::shared_ptr<Chunk> {
    if (finished_reading || failed() || (cancel && cancel->load())) {
      control.stop();
      return nullptr;
    }
    auto chunk = std::make_shared<Chunk>();
    // A read error travels down the pipeline like data, so the serial assemble stage reports
    // whichever problem comes first in the file (a bad token before a truncation, say).
    auto error_chunk = [&](Status status) {
      finished_reading = true;
      chunk->status = std::move(status);
      return chunk;
    };
    if (!reading) {
      auto at_end = source.AtEndIgnoringBlankLines();
      if (!at_end.ok()) {
        return error_chunk(at_end.status());
      }
      if (*at_end) {
        finished_reading = true;
        chunk->file_end = true;
        chunk->end_offset = source.offset();
        chunk->end_line = source.line_number() - 1;
        return chunk;
      }
      PtxHeader header;
      if (Status status = ReadPtxHeader(source, header); !status.ok()) {
        return error_chunk(status);
      }
      if (Status status = start_scan(header, false); !status.ok()) {
        return error_chunk(status);
      }
    }
    chunk->context = reading;
    chunk->first_line = source.line_number();
    auto taken = source.TakeLines(lines_left_in_band, chunk_bytes, chunk->text);
    if (!taken.ok()) {
      return error_chunk(taken.status());
    }
    if (*taken == 0) {
      return error_chunk(Status::BadInput(
          source.path() + ": line " + std::to_string(source.line_number()) + ": file ends after " +
          std::to_string(std::uint64_t{reading->scan.columns} * reading->scan.rows -
                         lines_left_in_scan) +
          " of the " + std::to_string(std::uint64_t{reading->scan.columns} * reading->scan.rows) +
          " points that the PTX header at line " + std::to_string(reading->header.line) +
          " declares"));
    }
    lines_left_in_band -= *taken;
    lines_left_in_scan -= *taken;
    chunk->end_offset = source.offset();
    chunk->end_line = source.line_number() - 1;
    if (lines_left_in_band == 0) {
      chunk->band_end = true;
      column_in_scan += band_width_columns;
      if (lines_left_in_scan == 0) {
        chunk->scan_end = true;
        reading.reset();
        ++scan_index;
      } else {
        band_width_columns = std::min(settings.tile_size, reading->scan.columns - column_in_scan);
        lines_left_in_band = std::uint64_t{band_width_columns} * reading->scan.rows;
      }
    }
    return chunk;
  };

  auto parse_stage = [&](std::shared_ptr<Chunk> chunk) -> std::shared_ptr<Chunk> {
    if (!chunk || chunk->file_end || !chunk->status.ok() || failed()) return chunk;
    chunk->status = ParsePtxPoints(chunk->text, chunk->first_line, source.path(), chunk->points);
    chunk->text.clear();
    chunk->text.shrink_to_fit();
    if (chunk->status.ok())
      QuantizePoints(chunk->points, settings.quantum, chunk->context->scan.pose, chunk->quantized);
    chunk->points = PtxPoints{};
    return chunk;
  };

  auto assemble_stage = [&](std::shared_ptr<Chunk> chunk) -> std::shared_ptr<Chunk> {
    if (!chunk || failed()) return chunk;
    if (!chunk->status.ok()) {
      fail(chunk->status);
      return chunk;
    }
    if (chunk->file_end) {
      if (ledger.scans.empty()) {
        fail(Status::BadInput(source.path() + ": holds no PTX scan"));
        return chunk;
      }
      ledger.done = true;
      ledger.in_scan = false;
      ledger.offset = chunk->end_offset;
      ledger.line = chunk->end_line;
      chunk->ledger = ledger;
      return chunk;
    }
    if (chunk->context != assembling) {
      assembling = chunk->context;
      const ScanContext& context = *assembling;
      ScanInfo scan = context.scan;
      // A scan has colour when its first lines carry r g b (a resumed scan keeps its decision).
      scan.has_colour =
          context.resumed ? progress.scan_has_colour : chunk->quantized.with_colour > 0;
      scan_has_colour = scan.has_colour;
      builder = std::make_unique<LatticeBuilder>(scan, settings.quantum, context.start_column,
                                                 context.resumed_stats, context.resumed_angles);
      // The scan id is reserved (next_scan_id advanced) with the scan's first committed band.
      reserve_scan_id = !context.resumed;
    }
    result.lines += chunk->quantized.size();
    result.clamped_intensity += chunk->quantized.clamped_intensity;
    if (Status status = builder->Add(chunk->quantized, chunk->band); !status.ok()) {
      fail(status.WithContext(source.path() + ": line " + std::to_string(chunk->first_line)));
      return chunk;
    }
    chunk->quantized = QuantizedPoints{};
    if (chunk->band) chunk->band_scan = builder->scan();
    if (chunk->band_end) {
      chunk->new_scan = std::exchange(reserve_scan_id, false);
      ledger.in_scan = !chunk->scan_end;
      ledger.offset = chunk->end_offset;
      ledger.line = chunk->end_line;
      ledger.scan_id = assembling->scan.id;
      ledger.scan_has_colour = scan_has_colour;
      ledger.header = assembling->header;
      ledger.next_column = builder->next_column();
      ledger.stats = builder->stats();
      ledger.angles = builder->angles();
      if (chunk->scan_end) {
        chunk->published = builder->FinishedScan();
        ledger.scans.push_back(chunk->published.id);
        ledger.next_scan_index = assembling->index_in_file + 1;
        ledger.stats = {};
        ledger.angles = {};
        ledger.next_column = 0;
      } else {
        ledger.next_scan_index = assembling->index_in_file;
      }
      chunk->ledger = ledger;
    }
    return chunk;
  };

  auto encode_stage = [&](std::shared_ptr<Chunk> chunk) -> std::shared_ptr<Chunk> {
    if (!chunk || failed()) return chunk;
    if (chunk->band) {
      auto tiles = BuildBandTiles(*chunk->band, chunk->band_scan, settings.quantum);
      chunk->band.reset();
      if (!tiles.ok()) {
        fail(tiles.status().WithContext(source.path() + ": line " +
                                        std::to_string(chunk->first_line)));
        return chunk;
      }
      chunk->tiles = std::move(tiles).value();
    }
    PointCodecOptions options;
    options.zstd_level = settings.zstd_level;
    for (const PointTile& tile : chunk->tiles) {
      auto blob = EncodePointTile(tile, options);
      if (!blob.ok()) {
        fail(blob.status());
        return chunk;
      }
      chunk->blobs.push_back(std::move(blob).value());
    }
    return chunk;
  };

  auto write_stage = [&](std::shared_ptr<Chunk> chunk) {
    if (!chunk || failed()) return;
    if (!chunk->band_end && !chunk->file_end) return;
    WriteBatch batch;
    std::uint64_t points = 0;
    for (std::size_t i = 0; i < chunk->tiles.size(); ++i) {
      batch.Put(Db::kTiles, EncodeTileKey(chunk->tiles[i].header.key), std::move(chunk->blobs[i]));
      points += chunk->tiles[i].size();
    }
    if (chunk->new_scan)
      batch.Put(Db::kMeta, kNextScanIdKey, BigEndian32(chunk->context->scan.id + 1));
    if (chunk->scan_end) {
      PutScan(batch, chunk->published);
      result.scans.push_back(chunk->published);
    }
    batch.Put(Db::kLedger, LedgerKey(chunk->ledger.path), EncodeSourceProgress(chunk->ledger));
    const std::uint64_t bytes_done = chunk->end_offset;
    if (Status status = writer.Submit(std::move(batch)); !status.ok()) {
      fail(status);
      return;
    }
    progress = chunk->ledger;
    result.points += points;
    if (reporter) reporter->Advance(bytes_done - std::min(bytes_done, reporter->done()), points);
  };

  tbb::task_arena arena(static_cast<int>(std::max(1u, settings.threads)));
  arena.execute([&] {
    tbb::parallel_pipeline(
        tokens, tbb::make_filter<void, std::shared_ptr<Chunk>>(tbb::filter_mode::serial_in_order,
                                                               read_stage) &
                    tbb::make_filter<std::shared_ptr<Chunk>, std::shared_ptr<Chunk>>(
                        tbb::filter_mode::parallel, parse_stage) &
                    tbb::make_filter<std::shared_ptr<Chunk>, std::shared_ptr<Chunk>>(
                        tbb::filter_mode::serial_in_order, assemble_stage) &
                    tbb::make_filter<std::shared_ptr<Chunk>, std::shared_ptr<Chunk>>(
                        tbb::filter_mode::parallel, encode_stage) &
                    tbb::make_filter<std::shared_ptr<Chunk>, void>(
                        tbb::filter_mode::serial_in_order, write_stage));
  });
  if (Status flushed = writer.Flush(); !flushed.ok()) fail(flushed);
  if (!failure.ok()) return failure;
  if (cancel && cancel->load() && !progress.done)
    return Status::Cancelled(source.path() + ": interrupted at line " +
                             std::to_string(progress.line) +
                             "; finished bands are committed, rerun the same command to resume");
  return result;
}

}  // namespace asbuilt
