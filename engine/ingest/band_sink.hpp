// BandSink: the end of the point-cloud ingest paths: encodes the tiles of one finished band in
// parallel and submits them to the single writer together with the file's ledger record, in one
// batch, so the ledger always describes exactly what is committed; the last band publishes the
// scan (its ScanInfo in the same batch).
//
// Ledger records of a file with several scans (E57): while scan k (index `index_in_file`) is
// being written the record says in_scan with its id and keeps the ids published before it;
// publishing appends its id, moves next_scan_index past it and marks the file done when it is
// the last scan. An interrupted scan is restarted from its start by the driver (its partial
// tiles deleted, its id reused), so the archive ends as an uninterrupted ingest leaves it.
// Encoding and committing are also offered apart (EncodeBand on any thread, Commit in band
// order), for pipelines that encode several bands at once.
// Also ByteProgress: progress in bytes of the file across several passes.
// Thread-safety: EncodeBand is reentrant; a BandSink is used by one thread at a time.
#pragma once

#include <oneapi/tbb/task_arena.h>

#include <array>
#include <cstdint>
#include <vector>

#include "engine/ingest/ingest_ledger.hpp"
#include "engine/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {

// The tiles of a band, encoded.
struct EncodedBand {
  std::vector<std::array<std::uint8_t, kTileKeySize>> keys;
  std::vector<std::vector<std::uint8_t>> blobs;
};

// Encodes `tiles` (on the calling thread).
Result<EncodedBand> EncodeBand(const std::vector<PointTile>& tiles, int zstd_level);

struct BandSinkSettings {
  int zstd_level = 1;
  std::uint32_t index_in_file = 0;  // of the scan being written
  bool last_in_file = true;         // publishing it finishes the file
};

class BandSink {
 public:
  // `progress` holds the file's record (the scans published before this one); it is updated to
  // what each Submit committed. `reserve_scan_id`: the first batch also advances the archive's
  // next scan id past `scan_id`.
  BandSink(const BandSinkSettings& settings, SourceProgress& progress, std::uint32_t scan_id,
           bool reserve_scan_id, TileWriter& writer, tbb::task_arena& arena);

  // Encodes and submits `tiles` (any number, none included) with the ledger record; `published`
  // (the finished scan) on the last band.
  Status Submit(std::vector<PointTile> tiles, const ScanInfo* published);
  // Submits an encoded band, as Submit does.
  Status Commit(EncodedBand band, const ScanInfo* published);

 private:
  BandSinkSettings settings_;
  SourceProgress& progress_;
  std::vector<std::uint32_t> published_before_;
  std::uint32_t scan_id_;
  bool reserve_;
  TileWriter& writer_;
  tbb::task_arena& arena_;
};

struct ByteProgress {
  ProgressReporter* reporter = nullptr;
  std::uint64_t last = 0;
  void Start(std::uint64_t at) { last = at; }
  void To(std::uint64_t offset, std::uint64_t points) {
    if (!reporter) return;
    reporter->Advance(offset > last ? offset - last : 0, points);
    last = std::max(last, offset);
  }
};

}  // namespace asbuilt
