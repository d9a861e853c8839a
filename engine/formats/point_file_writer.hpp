// PointFileWriter: points out as PLY, PCD or XYZ — the one writer of each point format, shared by
// `export-points`, `query points` and whatever else writes clouds.
//
// Owns the formats' layouts:
// - PLY: binary little-endian; double x y z, float intensity, then uchar red green blue when the
//   points have colour, then float nx ny nz confidence when they have normals;
// - PCD v0.7 binary: x y z as F8, intensity F4, rgb packed U4 ((r << 16) | (g << 8) | b) when
//   coloured, normal_x normal_y normal_z confidence F4 when with normals; one row (HEIGHT 1);
// - XYZ: text `x y z intensity [nx ny nz confidence]`, coordinates with `decimals` decimals,
//   intensity and normals with 6.
// Thread-safety: one thread at a time (it writes to one OutputFile).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "engine/formats/output_file.hpp"

namespace asbuilt {

enum class PointFileFormat { kPly, kXyz, kPcd };

// "ply" | "xyz" | "pcd", or from an output file's extension (.ply, .xyz, .txt, .pcd);
// kInvalidArgument otherwise.
Result<PointFileFormat> ParsePointFileFormat(std::string_view name);

struct PointFields {
  bool colour = false;                         // uchar red green blue
  bool normals = false;                        // float nx ny nz confidence
  int decimals = 5;                            // XYZ coordinates
  std::string comment = "written by asbuilt";  // PLY comment, PCD header line
};

class PointFileWriter {
 public:
  // REQUIRES: `out` outlives the writer.
  PointFileWriter(OutputFile& out, PointFileFormat format, PointFields fields);

  // The header of a file of `count` points. REQUIRES: called once, before any Point.
  Status Header(std::uint64_t count);
  // One point: `rgb` (3 bytes) is read when the fields have colour, `normal` (nx ny nz
  // confidence) when they have normals.
  Status Point(const double position[3], float intensity, const std::uint8_t* rgb,
               const float* normal);

 private:
  OutputFile& out_;
  PointFileFormat format_;
  PointFields fields_;
};

}  // namespace asbuilt
