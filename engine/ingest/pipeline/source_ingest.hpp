// SourceIngest: the scans of one source file into the archive, in file order, under the file's
// ledger record; the per-format policy around IngestScan (scan_ingest.hpp):
//   - which scans a file holds: PTX scans one after another as the file (or stream) goes, E57 one
//     per data3D entry with points (entries without are skipped and said so), every other format
//     one; each becomes scan "<stem>-<index in file>" under the next scan id (standard input's
//     "stdin-<n>", numbered on past the archive's earlier ones); under a `--replace`
//     (source_replace.hpp) the file's k-th scan takes the k-th replaced scan's id and name;
//   - resume: PTX continues the scan in progress after its last committed band (its reading
//     position, statistics and angles from the ledger); the others keep the scans published before
//     the interruption, delete the tiles of the one in progress and ingest it again from its
//     start under the same id — the simplest design that ends identical to an uninterrupted
//     ingest (a structured scan's placement may need a pass over the whole scan first);
//   - bad input: the failing scan was never visible; its tiles are deleted, and the file's record
//     when no scan of it was published (and no --replace plan is kept in it), so the archive
//     holds exactly the scans committed before;
//   - what the report says (scans, points, clamped intensities, notes: E57 scans and images, the
//     origin a LAS cloud was binned around, points dropped at the origin).
// Thread-safety: one at a time per archive (the ingest driver holds the archive lock).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/ingest/formats/e57_reader.hpp"
#include "engine/ingest/formats/format_detect.hpp"
#include "engine/ingest/formats/point_reader.hpp"
#include "engine/ingest/ingest.hpp"
#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "engine/ingest/pipeline/scan_ingest.hpp"
#include "engine/ingest/sources/text_source.hpp"
#include "storage/image_blob.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {

struct SourceInput {
  std::string file;        // as the user gave it ("-": standard input)
  std::string input;       // the path to read (standard input's spill file for a cloud)
  std::string spill_path;  // that spill file, which messages call "-" ("" when none)
  InputFormat format = InputFormat::kPtx;
  TextSource* stream = nullptr;  // PTX: the text to stream from, positioned where reading starts
  // The ledger's record of an interrupted ingest of this file that is resumed; else none.
  std::optional<SourceProgress> resumed;
  std::uint32_t name_base = 0;  // standard input: its scan of index i is "stdin-<name_base + i>"
};

class SourceIngest {
 public:
  // `progress` is the file's record to write (a fresh one, or the resumed one); `next_scan_id`
  // advances past the ids the file's scans take.
  SourceIngest(TileStore& store, const IngestOptions& options, double quantum,
               const WriterOptions& writer_options, SourceInput input, SourceProgress progress,
               std::uint32_t& next_scan_id, const std::atomic<bool>* cancel);

  // Ingests the file's scans into `ingested` (scans, points, notes).
  Status Run(IngestedFile& ingested);

 private:
  Status RunPtx(IngestedFile& ingested);
  // PTX's scans as the file goes, the file marked done at its end.
  Status StreamPtx(TextSource& source, TileWriter& writer, ProgressReporter& reporter,
                   IngestedFile& ingested);
  Status RunCloud(IngestedFile& ingested);
  // The scans of a cloud file, by index in the file (E57: those with points; the others noted).
  Status ListCloudScans(std::vector<std::uint32_t>& scans, IngestedFile& ingested);
  Result<std::unique_ptr<PointReader>> OpenCloudScan(std::uint32_t index) const;
  // The blobs of the E57 images `images` (document indices) under scan `scan_id`'s image keys
  // (storage/image_blob.hpp), the k-th as image k, before the scan is ingested: its ScanInfo,
  // published with its last band, lists them, and its clean-up deletes them with its tiles.
  Status StoreImages(std::uint32_t scan_id, const std::vector<std::size_t>& images);
  // The report of a scan: it, its points, and what the user should know about how it was read.
  void NoteCloudScan(const ScanIngestResult& result, const CloudHeader& header,
                     IngestedFile& ingested) const;
  // The settings of the file's next scan (after those published); `index` its index in the file.
  ScanIngestSettings SettingsFor(std::uint32_t index) const;
  // The id of the file's next scan: the replaced scan's of its rank, else a new one.
  std::uint32_t NextScanId() const;
  // What --replace did (the plan, which scans kept their ids), into the report.
  void NoteReplaced(IngestedFile& ingested) const;
  // One scan; on bad input, the clean-up (see above).
  Result<ScanIngestResult> IngestOne(PointReader& reader, const ScanIngestSettings& settings,
                                     std::uint32_t scan_id, bool reserve, TileWriter& writer,
                                     ProgressReporter* reporter);
  Status CleanUpBadInput(TileWriter& writer);
  // Messages about standard input name "-", not the spill file that holds it.
  Status Renamed(const Status& status) const;
  std::string Stem() const;

  TileStore& store_;
  const IngestOptions& options_;
  const double quantum_;
  const WriterOptions writer_options_;
  const SourceInput input_;
  SourceProgress progress_;
  const std::vector<ReplacedScan> plan_;  // --replace: the scans replaced, in file order
  std::uint32_t& next_scan_id_;
  const std::atomic<bool>* cancel_;
  std::shared_ptr<const E57File> e57_;  // an E57 file, opened once for all its scans
};

}  // namespace asbuilt
