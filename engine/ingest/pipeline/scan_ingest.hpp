// IngestScan: one scan — read by any PointReader — into the archive, through the path its
// lattice asks for: a structured scan (PTX, organized PCD, indexed E57) keeps its lattice
// (lattice_ingest.hpp), an unstructured cloud (PLY, PCD, XYZ, LAS, E57 without indices) is
// binned into an angular grid around its origin (binned_ingest.hpp).
//
// Owns: the settings and result every path shares, the scan record's common fields (id, names,
// source, tile size, colour, pose), the scan's frame (cloud_frame.hpp; --origin applies to
// unstructured scans only: a lattice keeps the pose of the scanner that recorded it), and the
// ScanWriter the path commits through. The scan is published (ScanInfo written) with its last
// band; until then every band's batch carries the ledger record (scan_writer.hpp).
// Thread-safety: one call at a time per archive (the ingest driver holds the archive lock).
#pragma once

#include <array>
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "engine/ingest/formats/point_reader.hpp"
#include "engine/ingest/pipeline/cloud_frame.hpp"
#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "engine/ingest/pipeline/scan_writer.hpp"
#include "engine/run/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/blob_codec.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {

// The committed state of a resumable scan resumed mid-way (from the ledger).
struct ScanResume {
  std::uint32_t next_column = 0;
  ScanStats stats;
  AngleEstimate angles;
};

struct ScanIngestSettings {
  double quantum = 1e-4;
  std::uint32_t tile_size = 64;
  int zstd_level = kTileZstdLevel;
  unsigned threads = 2;
  std::uint64_t memory_bytes = 1ull << 30;
  std::string name;       // how messages call the file
  std::string scan_name;  // "<stem>-<index in file>"
  std::string spill_dir;  // for spill files; removed with its content afterwards
  std::optional<std::array<double, 3>> origin;  // unstructured scans: overrides the viewpoint
  double resolution = 0;                        // radians; 0 = fitted to the points
  // Files with several scans (E57, PTX): which one this is; the last of a file whose scans are
  // known in advance marks the file done.
  std::uint32_t index_in_file = 0;
  bool last_in_file = true;
  std::string source_name;          // the scan's name inside its file (E57)
  std::vector<SourceImage> images;  // images the file holds for the scan (E57)
  // Resumable scans (PTX): the header every ledger record keeps, and where a scan resumed
  // mid-way stands.
  std::optional<PtxHeader> resumable;
  std::optional<ScanResume> resume;
};

struct ScanIngestResult {
  ScanInfo scan;
  std::uint64_t points = 0;        // stored by this run
  std::uint64_t input_points = 0;  // read (valid ones)
  std::uint64_t dropped = 0;       // binned: at the origin itself (no direction)
  std::uint64_t clamped_intensity = 0;
  // Binned: the bounding-box centre the cloud was binned around, its points lying far from 0,0,0.
  std::optional<std::array<double, 3>> recentred;
  std::string placement;    // indexed scans: how the lattice was assembled (lattice_ingest.hpp)
  std::string camera_note;  // organized clouds: the camera fitted, or why none fits
};

// What a path (lattice_ingest.hpp, binned_ingest.hpp) ingests one scan with.
struct ScanJob {
  PointReader& reader;
  const ScanIngestSettings& settings;
  CloudFrame frame;  // input → scanner frame
  ScanInfo scan;     // the common fields; the path adds the grid and the statistics
  ScanWriter& writer;
  ProgressReporter* reporter;
  const std::atomic<bool>* cancel;
};

// Ingests the scan `reader` is positioned on as scan `scan_id`; `progress` (the file's record)
// is updated to what was committed. `reserve_scan_id`: advance the archive's next scan id with
// the first batch. kCancelled when `cancel` turns true before the scan is published (bands
// written so far stay: a resumable scan continues after them, another is restarted by the
// driver, which deletes them first).
Result<ScanIngestResult> IngestScan(PointReader& reader, const ScanIngestSettings& settings,
                                    SourceProgress& progress, std::uint32_t scan_id,
                                    bool reserve_scan_id, TileWriter& writer,
                                    ProgressReporter* reporter, const std::atomic<bool>* cancel);

}  // namespace asbuilt
