// IngestPointCloud: one point cloud — a PLY, PCD, XYZ or LAS file, or one scan of an E57 file —
// into the archive as one scan.
//
// Unstructured clouds are binned into an angular grid (index/angular_grid.hpp) around the scan's
// origin: --origin when given, else the reader's viewpoint (PCD VIEWPOINT with its rotation, an
// E57 scan's pose, a LAS file's bounding-box centre), else 0,0,0 (cloud_frame.hpp; E57 points
// arrive in their scan's frame and are stored as they are when the pose is the scanner's).
// Indexed clouds (E57 structured scans) keep their lattice through indexed_ingest.hpp. The stored
// scanner-frame coordinates are the input seen from that origin (pose = the origin's transform),
// quantised; angles come from the quantised coordinates, so a stored point lies in the cell its own
// direction names (computed exactly as DirectionOf and AngularGrid::CellOf would, at the cost of
// cheap approximations: fast_direction.hpp). The nearer point wins a cell (CellBand; at equal
// distance the smaller point data, so the winner never depends on the order of the points); each
// loser is a collision in ScanStats::collisions; no_return counts the empty cells of the grid.
// Every step runs on all threads and the archive is the same at any thread count, chunk size or
// budget. Memory stays bounded for any input size, in three steps:
//   1. a pass over the file fills an AngularExtent (6.5 MB of direction counts; one part per
//      thread, merged exactly) and fixes the grid and the float-intensity scale;
//   2. a second pass computes each point's cell. When the whole grid fits half of the memory
//      budget (32 bytes a cell) the points go straight into it, offered from every thread at once
//      (one-byte cell locks); otherwise the grid is cut into at most 256 groups of whole
//      tile-column bands that each fit, and the points are appended to one spill file per group
//      (37 bytes a point, under <archive>/ingest-spill/; grouped in the parallel stage, written
//      in the serial one);
//   3. each group is placed from its spill file (in parallel) and its bands are cut into tiles
//      and encoded several at once, committed one band at a time in column order.
// Re-reading the input costs a second parse, but keeps the common case (grid fits) free of
// temporary files; spilling costs one write and read of 37 bytes a point only when needed.
// An organized PCD cloud (HEIGHT > 1) keeps its lattice: grid column = PCD column, grid row = PCD
// row. Its rows arrive row-major, so it is buffered a band of T *rows* at a time (memory T ×
// WIDTH cells) and each band becomes one row of tiles — the transpose of PTX's column bands.
// Float intensities: kept as they are when all lie in 0..1; otherwise divided by 255 or 65535,
// whichever is the smallest that bounds the largest value seen in step 1 (organized clouds, read
// in one pass, keep them as they are); what still falls outside 0..1 is clamped and counted.
// The scan is published (ScanInfo written) with its last band; every band's batch carries the
// ledger record (in_scan, scan id; band_sink.hpp) so an interrupted scan is restarted from scratch
// by the driver, which deletes the partial scan's tiles first and reuses its id: the result is
// then identical to an uninterrupted ingest.
// Thread-safety: one call at a time per archive (the ingest driver holds the archive lock).
#pragma once

#include <array>
#include <atomic>
#include <optional>
#include <string>

#include "engine/ingest/ingest_ledger.hpp"
#include "engine/ingest/point_reader.hpp"
#include "engine/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/blob_codec.hpp"
#include "storage/tile_writer.hpp"

namespace asbuilt {

struct CloudIngestSettings {
  double quantum = 1e-4;
  std::uint32_t tile_size = 64;
  int zstd_level = kTileZstdLevel;
  unsigned threads = 2;
  std::uint64_t memory_bytes = 1ull << 30;
  std::string name;       // how messages call the file
  std::string scan_name;  // "<stem>-0"
  std::string spill_dir;  // for spill files; removed with its content afterwards
  std::optional<std::array<double, 3>> origin;  // overrides the file's viewpoint
  double resolution = 0;                        // radians; 0 = fitted to the points
  // Files with several scans (E57): which one this is; the last one marks the file done.
  std::uint32_t index_in_file = 0;
  bool last_in_file = true;
  std::string source_name;          // the scan's name inside its file (E57)
  std::vector<SourceImage> images;  // images the file holds for the scan (E57)
};

struct CloudIngestResult {
  ScanInfo scan;
  std::uint64_t points = 0;        // stored
  std::uint64_t input_points = 0;  // read (valid ones)
  std::uint64_t dropped = 0;       // at the origin itself (no direction)
  std::uint64_t clamped_intensity = 0;
  std::string placement;  // indexed scans: how the lattice was assembled (indexed_ingest.hpp)
};

// Ingests the cloud `reader` is positioned on as scan `scan_id`; `progress` (a fresh record for
// the file) is updated to what was committed. `reserve_scan_id`: advance the archive's next scan
// id with the first batch. kCancelled when `cancel` turns true (bands written so far stay as an
// invisible partial scan the driver deletes on the rerun).
Result<CloudIngestResult> IngestPointCloud(PointReader& reader, const CloudIngestSettings& settings,
                                           SourceProgress& progress, std::uint32_t scan_id,
                                           bool reserve_scan_id, TileWriter& writer,
                                           ProgressReporter* reporter,
                                           const std::atomic<bool>* cancel);

}  // namespace asbuilt
