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

Result<EncodedBand> EncodeTiles(const std::vector<PointTile>& tiles, int zstd_level,
                                const std::vector<LayerTile>& attribute_tiles) {
  if (!attribute_tiles.empty() && attribute_tiles.size() != tiles.size())
    return Status::Internal("a band's attribute tiles do not match its point tiles");
  EncodedBand band;
  PointCodecOptions options;
  options.zstd_level = zstd_level;
  LayerCodecOptions layer_options;
  layer_options.zstd_level = zstd_level;
  // The tiles in parallel (a narrow grid has fewer bands than threads; nested in a pipeline's
  // task this only lends idle workers), assembled in order: each point tile, then its attributes.
  const std::size_t per = attribute_tiles.empty() ? 1 : 2;
  band.blobs.resize(per * tiles.size());
  std::vector<Status> statuses(band.blobs.size());
  tbb::parallel_for(std::size_t{0}, band.blobs.size(), [&](std::size_t i) {
    auto blob = i % per == 0 ? EncodePointTile(tiles[i / per], options)
                             : EncodeLayerTile(attribute_tiles[i / per], layer_options);
    if (blob.ok())
      band.blobs[i] = std::move(blob).value();
    else
      statuses[i] = blob.status();
  });
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    for (std::size_t k = 0; k < per; ++k)
      ASBUILT_RETURN_IF_ERROR(statuses[per * i + k]);
    band.keys.push_back(EncodeTileKey(tiles[i].header.key));
    if (per == 2) band.keys.push_back(EncodeTileKey(attribute_tiles[i].header.key));
    band.points += tiles[i].size();
  }
  band.attributes = per == 2;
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
  if (band.attributes)
    PutLayer(batch, {kAttributesLayer, std::string(kAttributesLayerName), LayerKind::kValues});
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
