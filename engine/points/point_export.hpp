// ExportPoints: a scan's stored points back out as PLY, XYZ, PCD, LAS or E57.
//
// Owns: reading a scan's point tiles one band of tile columns at a time (memory: one band) and
// writing the points with a return in grid order, column by column like PTX (row 0 first within
// a column), in the scanner or the world frame, through the format's one writer
// (engine/formats/point_file_writer.hpp, which documents the layouts); which points a derived
// layer's export leaves out (the outliers smoothing flagged) and the labels of `detect`'s value
// layer `labels` (channel "primitive", uint32, algorithms/labels_layer.hpp: read here as any
// value layer, so engine needs nothing of algorithms).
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
  // "points"; "smoothed" (the smoothed positions, same properties; the points smoothing flagged
  // as outliers, which keep their raw positions, left out unless keep_flagged); "normals" (the
  // points plus float nx ny nz confidence: PLY properties, PCD fields normal_x normal_y normal_z
  // confidence, XYZ columns after the intensity and colour); "labels" (the points plus the
  // primitive id `detect` gave each, 0 = none: PLY `uint label`, PCD `label` U4, XYZ the last
  // column, LAS an extra-bytes field `label`; E57 refused; named `primitive` instead when the
  // scan has an attribute called `label`).
  std::string layer = "points";
  bool keep_flagged = false;  // smoothed: write the flagged outliers too (at their raw positions)
  bool pcd_double = false;    // PCD: x y z as float64 (PointFields::pcd_double)
};

// What an export wrote and left out.
struct PointExportReport {
  std::uint64_t points = 0;        // written
  std::uint64_t flagged_left = 0;  // smoothed: flagged outliers left out
  // PCD float32: the largest coordinate error float32 gave a written point (metres).
  double float32_error = 0;
};

// Writes the scan's points; returns how many (and, into `report` when given, what was left out
// and float32's error). kCorruption when a tile does not decode or the tiles hold a different
// number of points than the scan's record (the output is then incomplete and, for a file,
// removed); kNotFound when the layer, or one of its tiles, is missing; kBadInput for a `labels`
// layer that `detect` did not finish (rerun it); kInvalidArgument for labels as E57.
Result<std::uint64_t> ExportPoints(const TileStore& store, const ScanInfo& scan,
                                   const PointExportOptions& options, ProgressReporter* progress,
                                   PointExportReport* report = nullptr);

}  // namespace asbuilt
