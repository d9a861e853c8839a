// ScanWriter: the end of every ingest path: commits the encoded tiles of one band of a scan to the
// single writer together with the file's ledger record, in one batch, so the ledger always
// describes exactly what is committed; the scan's last band publishes it (its ScanInfo in the
// same batch), so a scan becomes visible only at its final commit.
//
// Ledger records (ingest_ledger.hpp): while scan k (index `index_in_file`) is being written the
// record says in_scan with its id and keeps the ids published before it; publishing appends its
// id and moves next_scan_index past it, and marks the file done when it is the last of a file
// whose scans are known in advance. Two kinds of scans:
//   - restartable (PLY, PCD, XYZ, LAS, E57): an interrupted scan is restarted from its start by the
//     driver (its partial tiles deleted, its id reused); the record holds no reading position;
//   - resumable (PTX): each band's record also holds where reading resumes (byte offset, line),
//     the scan's header, colour decision, next column, running statistics and angle estimate, so
//     the rerun continues after the last committed band; the file is marked done by a separate
//     record at its end (CommitFileEnd), as a PTX stream's scans are not known in advance.
// Every record carries the plan of a `--replace` in progress along (source_replace.hpp); the
// record that marks the file done drops it.
// A band with attribute tiles also puts the `attributes` layer's catalogue record (the same each
// time), so its tiles and the points they describe are always committed together.
// Also EncodeTiles, the tiles of a band encoded in parallel.
// Thread-safety: EncodeTiles is reentrant; a ScanWriter is used by one thread at a time (a
// pipeline's serial commit stage).
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "storage/archive_meta.hpp"
#include "storage/layer_tile.hpp"
#include "storage/point_tile.hpp"
#include "storage/tile_key.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {

// The tiles of a band, encoded.
struct EncodedBand {
  std::vector<std::array<std::uint8_t, kTileKeySize>> keys;
  std::vector<std::vector<std::uint8_t>> blobs;
  std::uint64_t points = 0;
  bool attributes = false;  // holds tiles of the `attributes` layer (kAttributesLayer)
};

// Encodes `tiles` and their `attribute_tiles` (none, or one per point tile) in parallel where
// idle threads are (the caller's arena).
Result<EncodedBand> EncodeTiles(const std::vector<PointTile>& tiles, int zstd_level,
                                const std::vector<LayerTile>& attribute_tiles = {});

// Where a resumable scan's reading resumes after a band.
struct ResumeMark {
  std::uint64_t offset = 0, line = 0;  // of the first byte and line after the band
  std::uint32_t next_column = 0;
  bool has_colour = false;  // the scan's colour decision
  ScanStats stats;          // of the bands committed, this one included
  AngleEstimate angles;     // folded through this band
};

struct ScanWriterSettings {
  std::uint32_t scan_id = 0;
  // The first batch also advances the archive's next scan id past scan_id.
  bool reserve_scan_id = true;
  std::uint32_t index_in_file = 0;  // of the scan being written
  bool last_in_file = true;         // publishing it finishes the file (restartable scans)
  // Resumable scans: the scan's PTX header, kept in every record.
  std::optional<PtxHeader> resumable;
};

class ScanWriter {
 public:
  // `progress` holds the file's record (the scans published before this one); it is updated to
  // what each Commit submitted.
  ScanWriter(const ScanWriterSettings& settings, SourceProgress& progress, TileWriter& writer);

  // Submits `band` with the ledger record; `published` (the finished scan) on the last band;
  // `mark` for resumable scans.
  Status Commit(EncodedBand band, const ScanInfo* published, const ResumeMark* mark);

 private:
  ScanWriterSettings settings_;
  SourceProgress& progress_;
  std::vector<std::uint32_t> published_before_;
  TileWriter& writer_;
};

// Marks a resumable file done: its record (as the last Commit left it) with done, no scan in
// progress and the position of the file's end.
Status CommitFileEnd(SourceProgress& progress, std::uint64_t offset, std::uint64_t line,
                     TileWriter& writer);

}  // namespace asbuilt
