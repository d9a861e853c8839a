// Ingest: scan files into an archive — the front door of asbuilt (README.md here).
//
// Owns: the driver around the per-file pipelines (pipeline/source_ingest.hpp): creating the
// archive, one writer at a time per archive (engine/run/archive_lock.hpp), the ledger's decision
// per file, standard input, recognising the format by content (formats/format_detect.hpp), and
// the report. The decision: a finished file is skipped, an interrupted one resumes, one whose
// size or mtime changed since its ingest (finished or not) is refused (kBadInput naming the file,
// what changed and `--replace`); `replace` ingests a file again, its scans keeping their ids and
// names and losing their derived layers (pipeline/source_replace.hpp; an interrupted replace
// finishes on the next call, with or without `replace`). No later ingest deletes a scan
// otherwise. Standard input (PTX streamed from it, the other formats copied to a spill file
// first) always adds new scans and never resumes: an interrupted one keeps the scans it
// finished and loses the one in progress (at once on cancel, else at the start of the next call).
// Thread-safety: one call per archive at a time (enforced by the lock across processes).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/ingest/formats/format_detect.hpp"  // DetectFormat, part of the API
#include "engine/run/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/blob_codec.hpp"

namespace asbuilt {

struct IngestOptions {
  std::string archive;
  std::vector<std::string> files;  // "-" = standard input (not resumable)
  std::uint32_t tile_size = 64;
  double quantum = 1e-4;       // for a new archive; an existing one keeps its own
  bool quantum_given = false;  // the user asked for `quantum`: it must match an existing archive
  bool replace = false;
  unsigned threads = 2;
  std::uint64_t memory_bytes = 1ull << 30;
  ProgressMode progress = ProgressMode::kAuto;
  int zstd_level = kTileZstdLevel;
  // Unstructured clouds (PLY, PCD, XYZ, LAS, E57 scans without a lattice): the scanner origin
  // that points are binned around (default: the file's viewpoint or the E57 scan's pose; LAS: the
  // centre of its bounding box; else 0,0,0) and the angular cell size in degrees (0: fitted to
  // the points, see engine/ingest/pipeline/binned_ingest.hpp).
  std::optional<std::array<double, 3>> origin;
  double resolution_degrees = 0;
  // A shard of a distributed ingest (sharded_ingest.hpp): the first id each file's scans take,
  // by position in `files` (empty: from the archive's next scan id, one file after another).
  std::vector<std::uint32_t> first_scan_ids;
};

// A scan that `replace` replaced: the file's scan of the same rank kept its id and name, or, when
// the file now holds fewer scans, it was deleted; with it went its derived layers, by name.
struct ReplacedScanReport {
  std::uint32_t id = 0;
  std::string name;
  std::vector<std::string> layers;
  bool kept = true;
};

struct IngestedFile {
  std::string path;
  bool skipped = false;  // finished earlier; nothing done
  bool resumed = false;
  std::vector<ScanInfo> scans;
  std::uint64_t points = 0, clamped_intensity = 0;
  double seconds = 0;
  // What the user should know about how the file was read (the origin a LAS cloud was binned
  // around, E57 scans and their images, skipped empty scans), one line each.
  std::vector<std::string> notes;
  std::vector<ReplacedScanReport> replaced;  // `replace`: the scans replaced, in file order
};

struct IngestReport {
  std::vector<IngestedFile> files;
};

// Ingests every file in order. Stops at the first failure: kBadInput names file and line (the
// partial scan of that file is removed, earlier scans stay) or a changed file, kCancelled when
// `cancel` turned true (finished bands committed; the same call resumes, except standard input),
// kIoError for the store.
Result<IngestReport> Ingest(const IngestOptions& options, const std::atomic<bool>* cancel);

}  // namespace asbuilt
