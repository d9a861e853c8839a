#include "engine/ingest/pipeline/scan_writer.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <utility>

#include "storage/blob_codec.hpp"

namespace asbuilt {
namespace {

// A finished file's record keeps no plan of a --replace (source_replace.hpp): it is complete.
void EndReplace(SourceProgress& ledger) {
  ledger.replacing.clear();
  ledger.replace_cleared = false;
}

}  // namespace

Result<EncodedBand> EncodeTiles(const std::vector<PointTile>& tiles, int zstd_level) {
  EncodedBand band;
  PointCodecOptions options;
  options.zstd_level = zstd_level;
  // The tiles in parallel (a narrow grid has fewer bands than threads; nested in a pipeline's
  // task this only lends idle workers), assembled in order.
  band.blobs.resize(tiles.size());
  std::vector<Status> statuses(tiles.size());
  tbb::parallel_for(std::size_t{0}, tiles.size(), [&](std::size_t i) {
    auto blob = EncodePointTile(tiles[i], options);
    if (blob.ok())
      band.blobs[i] = std::move(blob).value();
    else
      statuses[i] = blob.status();
  });
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    ASBUILT_RETURN_IF_ERROR(statuses[i]);
    band.keys.push_back(EncodeTileKey(tiles[i].header.key));
    band.points += tiles[i].size();
  }
  return band;
}

ScanWriter::ScanWriter(const ScanWriterSettings& settings, SourceProgress& progress,
                       TileWriter& writer)
    : settings_(settings),
      progress_(progress),
      published_before_(progress.scans),
      writer_(writer) {}

Status ScanWriter::Commit(EncodedBand band, const ScanInfo* published, const ResumeMark* mark) {
  if (settings_.resumable && !mark)
    return Status::Internal("a band of a resumable scan without its resume mark");
  WriteBatch batch;
  for (std::size_t i = 0; i < band.keys.size(); ++i)
    batch.Put(Db::kTiles, band.keys[i], std::move(band.blobs[i]));
  if (std::exchange(settings_.reserve_scan_id, false)) PutNextScanId(batch, settings_.scan_id + 1);
  SourceProgress ledger = progress_;
  ledger.scan_id = settings_.scan_id;
  ledger.scans = published_before_;
  ledger.in_scan = published == nullptr;
  ledger.next_scan_index = settings_.index_in_file + (published ? 1 : 0);
  if (published) {
    PutScan(batch, *published);
    ledger.scans.push_back(settings_.scan_id);
  }
  if (settings_.resumable) {
    // Resumable: the file is done only at its end (CommitFileEnd); a published scan leaves no
    // running state behind.
    ledger.done = false;
    ledger.offset = mark->offset;
    ledger.line = mark->line;
    ledger.header = *settings_.resumable;
    ledger.scan_has_colour = mark->has_colour;
    ledger.next_column = published ? 0 : mark->next_column;
    ledger.stats = published ? ScanStats{} : mark->stats;
    ledger.angles = published ? AngleEstimate{} : mark->angles;
  } else {
    ledger.done = published && settings_.last_in_file;
    ledger.offset = 0;
    ledger.line = 0;
  }
  if (ledger.done) EndReplace(ledger);
  batch.Put(Db::kLedger, LedgerKey(ledger.path), EncodeSourceProgress(ledger));
  ASBUILT_RETURN_IF_ERROR(writer_.Submit(std::move(batch)));
  progress_ = ledger;
  return Status::Ok();
}

Status CommitFileEnd(SourceProgress& progress, std::uint64_t offset, std::uint64_t line,
                     TileWriter& writer) {
  SourceProgress ledger = progress;
  ledger.done = true;
  ledger.in_scan = false;
  EndReplace(ledger);
  ledger.offset = offset;
  ledger.line = line;
  WriteBatch batch;
  batch.Put(Db::kLedger, LedgerKey(ledger.path), EncodeSourceProgress(ledger));
  ASBUILT_RETURN_IF_ERROR(writer.Submit(std::move(batch)));
  progress = ledger;
  return Status::Ok();
}

}  // namespace asbuilt
