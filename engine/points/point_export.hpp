// ExportPoints: a scan's stored points back out as PLY, XYZ or PCD.
//
// Owns: reading a scan's point tiles one band of tile columns at a time (memory: one band) and
// writing the points with a return in grid order, column by column like PTX (row 0 first within
// a column), in the scanner or the world frame, through the format's one writer
// (engine/formats/point_file_writer.hpp, which documents the layouts).
// Thread-safety: reads one snapshot; safe beside a writer.
#pragma once

#include <cstdint>
#include <string>

#include "engine/formats/point_file_writer.hpp"
#include "engine/run/progress.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

enum class CoordinateFrame { kScanner, kWorld };

// "scanner" | "world"; kInvalidArgument otherwise.
Result<CoordinateFrame> ParseCoordinateFrame(std::string_view name);

struct PointExportOptions {
  PointFileFormat format = PointFileFormat::kPly;
  CoordinateFrame frame = CoordinateFrame::kScanner;
  std::string output;  // a path, or "-" for standard output
  // "points"; "smoothed" (the smoothed positions, same properties); "normals" (the points plus
  // float nx ny nz confidence: PLY properties, PCD fields normal_x normal_y normal_z confidence,
  // XYZ columns after the intensity).
  std::string layer = "points";
};

// Writes the scan's points; returns how many. kCorruption when a tile does not decode or the
// tiles hold a different number of points than the scan's record (the output is then incomplete
// and, for a file, removed); kNotFound when the layer, or one of its tiles, is missing.
Result<std::uint64_t> ExportPoints(const TileStore& store, const ScanInfo& scan,
                                   const PointExportOptions& options, ProgressReporter* progress);

}  // namespace asbuilt
