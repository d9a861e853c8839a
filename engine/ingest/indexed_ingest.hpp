// IngestIndexed: a structured scan whose points each name their lattice cell (E57 rowIndex /
// columnIndex), arriving in any order, into tiles in bounded memory.
//
// The lattice is kept exactly: grid column = the point's column, grid row = its row; cells no
// point names are no-return cells; a second point for a cell (another return, a duplicate) is
// resolved nearest-wins and counted as a collision. How the cells are held depends on the size
// of the grid against a quarter of the memory budget (32 bytes a cell):
//   - the whole grid fits: one pass straight into it, any order;
//   - otherwise a cheap first pass reads only the index fields (PointReader::SetIndicesOnly) and
//     finds the order: when the points come band by band of T columns (column-major, the usual
//     order of terrestrial scanners) a band of T columns is open at a time, as for PTX; when they
//     come band by band of T rows (row-major) a band of T rows, as for an organized PCD;
//   - in any other order the points are spilled to one file per group of column bands that fits
//     the budget (37 bytes a point, under the spill directory) and each group is assembled from
//     its file, as the binned path does.
// A float intensity without limits (E57 without intensityLimits) is scaled like the binned path's
// (kept in 0..1, else divided by 255 or 65535), from its maximum in a first pass over all fields.
// The nominal angles of the grid (azimuth per column, zenith per row) are estimated as PTX's are:
// the azimuth of each column's first sampled point and a least-squares line of zenith over rows
// sampled every 8th row; a full turn of azimuth makes the grid wrap.
// Thread-safety: one call at a time per archive.
#pragma once

#include <atomic>
#include <string>

#include "engine/ingest/band_sink.hpp"
#include "engine/ingest/cloud_frame.hpp"
#include "engine/ingest/point_reader.hpp"
#include "engine/progress.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt {

struct IndexedIngestSettings {
  double quantum = 1e-4;
  std::uint32_t tile_size = 64;
  unsigned threads = 2;
  std::uint64_t memory_bytes = 1ull << 30;
  std::string name;       // how messages call the file
  std::string spill_dir;  // for spill files; removed with its content afterwards
};

struct IndexedIngestResult {
  ScanInfo scan;  // as published
  std::uint64_t input_points = 0, clamped_intensity = 0;
  const char* placement = "";  // "whole grid", "column bands", "row bands" or "spilled"
};

// REQUIRES: reader.header().indexed; `scan` carries id, name, source, tile size, colour, pose.
Result<IndexedIngestResult> IngestIndexed(PointReader& reader,
                                          const IndexedIngestSettings& settings,
                                          const CloudFrame& frame, ScanInfo scan, BandSink& sink,
                                          ProgressReporter* reporter,
                                          const std::atomic<bool>* cancel);

}  // namespace asbuilt
