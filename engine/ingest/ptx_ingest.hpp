// IngestPtx: one PTX file (several scans possible) into the archive, as a TBB pipeline
//   read lines (serial) → parse (parallel) → assemble bands (serial) → encode tiles (parallel)
//   → submit to the single writer (serial)
// with a bounded number of chunks in flight, so memory follows the budget, not the file size.
// Chunks never straddle a band of T columns, so every band's tiles are committed together with
// the ledger record that says where reading resumes. A scan's ScanInfo is written with its last
// band: a scan becomes visible only at its final commit.
// Thread-safety: one call at a time per archive (the ingest driver holds the archive lock).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "engine/ingest/ingest_ledger.hpp"
#include "engine/ingest/text_source.hpp"
#include "engine/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/blob_codec.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {

struct PtxIngestSettings {
  double quantum = 1e-4;
  std::uint32_t tile_size = 64;
  int zstd_level = kTileZstdLevel;
  unsigned threads = 2;
  std::uint64_t memory_bytes = 1ull << 30;
  std::string scan_name_stem;  // scans are named "<stem>-<index in file>"
};

struct PtxIngestResult {
  std::vector<ScanInfo> scans;  // published by this call, in file order
  std::uint64_t points = 0, lines = 0, clamped_intensity = 0;
};

// Ingests from `source` starting at `progress` (a fresh record, or one read from the ledger to
// resume); `progress` is updated to what was committed. `next_scan_id` is the id the next new
// scan takes (advanced as scans start). Stops early, with kCancelled and everything finished
// committed, when `cancel` becomes true. Bad input is kBadInput naming file and line.
Result<PtxIngestResult> IngestPtx(TextSource& source, SourceProgress& progress,
                                  const PtxIngestSettings& settings, std::uint32_t& next_scan_id,
                                  TileWriter& writer, ProgressReporter* reporter,
                                  const std::atomic<bool>* cancel);

}  // namespace asbuilt
