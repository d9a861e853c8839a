#include "engine/ingest/band_sink.hpp"

#include <oneapi/tbb/parallel_for.h>

#include <utility>

#include "storage/blob_codec.hpp"

namespace asbuilt {
namespace {

std::vector<std::uint8_t> BigEndian32(std::uint32_t value) {
  return {static_cast<std::uint8_t>(value >> 24), static_cast<std::uint8_t>(value >> 16),
          static_cast<std::uint8_t>(value >> 8), static_cast<std::uint8_t>(value)};
}

}  // namespace

Result<EncodedBand> EncodeBand(const std::vector<PointTile>& tiles, int zstd_level) {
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
  }
  return band;
}

BandSink::BandSink(const BandSinkSettings& settings, SourceProgress& progress,
                   std::uint32_t scan_id, bool reserve_scan_id, TileWriter& writer,
                   tbb::task_arena& arena)
    : settings_(settings),
      progress_(progress),
      published_before_(progress.scans),
      scan_id_(scan_id),
      reserve_(reserve_scan_id),
      writer_(writer),
      arena_(arena) {}

Status BandSink::Submit(std::vector<PointTile> tiles, const ScanInfo* published) {
  std::vector<std::vector<std::uint8_t>> blobs(tiles.size());
  std::vector<Status> statuses(tiles.size());
  PointCodecOptions options;
  options.zstd_level = settings_.zstd_level;
  arena_.execute([&] {
    tbb::parallel_for(std::size_t{0}, tiles.size(), [&](std::size_t i) {
      auto blob = EncodePointTile(tiles[i], options);
      if (blob.ok())
        blobs[i] = std::move(blob).value();
      else
        statuses[i] = blob.status();
    });
  });
  EncodedBand band;
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    ASBUILT_RETURN_IF_ERROR(statuses[i]);
    band.keys.push_back(EncodeTileKey(tiles[i].header.key));
    band.blobs.push_back(std::move(blobs[i]));
  }
  return Commit(std::move(band), published);
}

Status BandSink::Commit(EncodedBand band, const ScanInfo* published) {
  WriteBatch batch;
  for (std::size_t i = 0; i < band.keys.size(); ++i)
    batch.Put(Db::kTiles, band.keys[i], std::move(band.blobs[i]));
  if (std::exchange(reserve_, false))
    batch.Put(Db::kMeta, kNextScanIdKey, BigEndian32(scan_id_ + 1));
  SourceProgress ledger = progress_;
  ledger.scan_id = scan_id_;
  ledger.offset = 0;
  ledger.line = 0;
  ledger.scans = published_before_;
  if (published) {
    PutScan(batch, *published);
    ledger.done = settings_.last_in_file;
    ledger.in_scan = false;
    ledger.scans.push_back(scan_id_);
    ledger.next_scan_index = settings_.index_in_file + 1;
  } else {
    ledger.done = false;
    ledger.in_scan = true;
    ledger.next_scan_index = settings_.index_in_file;
  }
  batch.Put(Db::kLedger, LedgerKey(ledger.path), EncodeSourceProgress(ledger));
  ASBUILT_RETURN_IF_ERROR(writer_.Submit(std::move(batch)));
  progress_ = ledger;
  return Status::Ok();
}

}  // namespace asbuilt
