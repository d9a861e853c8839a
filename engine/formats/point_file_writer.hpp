// PointFileWriter: points out as PLY, PCD, XYZ, LAS or E57 — the one writer of each point format,
// shared by `export-points`, `query points` and whatever else writes clouds.
//
// Owns the formats' layouts:
// - PLY: binary little-endian; double x y z, float intensity, then uchar red green blue when the
//   points have colour, then float nx ny nz confidence when they have normals, then the
//   attributes, then `uint label` with labels (uint32, as PCL's PLY reader maps a label);
// - PCD v0.7 binary, laid out as PCL's own point types read it: x y z as F4 (F8 only with
//   PointFields::pcd_double: PCL's PointXYZ* types and Open3D read F8 coordinates as garbage or
//   zeros), intensity F4, rgb as PCL packs it (SIZE 4 TYPE F COUNT 1 holding the bits 0x00RRGGBB,
//   the `rgb` float of PointXYZRGB) when coloured, normal_x normal_y normal_z confidence F4 with
//   normals, the attributes, `label` U4 with labels (PointXYZRGBL's); one row (HEIGHT 1);
//   VIEWPOINT 0 0 0 1 0 0 0. PCD has no offset field, and VIEWPOINT is the sensor's pose, which
//   PCL reads two ways: NormalEstimation takes sensor_origin_ as a point of the cloud's frame,
//   PCLVisualizer transforms the points by it. The identity is right for both in the scanner
//   frame (the scanner is the origin) and keeps a world-frame cloud where it is on screen;
// - XYZ: text `x y z intensity [r g b] [nx ny nz confidence] [label]`, coordinates with
//   `decimals` decimals, intensity and normals with 6, colour as 0..255 integers (the column
//   order of Leica PTS and of the XYZ reader's 7-column lines); no attributes (a header-less
//   text has no names for them);
// - attributes (the scan's `attributes` layer, PointFields::attributes): PLY one property per
//   component after the fields above, named as the attribute (`name_0`, `name_1`, ... for
//   several components), char/uchar/short/ushort/int/uint/float/double as the type is, and
//   int64/uint64 as double (PLY has no 64-bit integers: exact below 2^53); PCD one field each,
//   SIZE/TYPE/COUNT as its type and components (8-byte I and U kept); LAS the standard fields
//   of formats 6/7 by their names (LasAttributeMap) and every other attribute as extra bytes
//   (las_file_writer.hpp); E57 returnIndex, returnCount, isTimeStampInvalid and timeStamp
//   (E57Extra);
// - labels (PointFields::label, the `labels` layer of `detect`): LAS as an extra-bytes field
//   `label` (uint32, data type 5: LAS 1.4 has no standard field for an object id, and point
//   source ID means the flight line); E57 refuses them (no standard field either);
// - LAS 1.4 and E57: through LasFileWriter and E57FileWriter (las_file_writer.hpp,
//   e57_file_writer.hpp, which document the layouts), intensity as 16 bits, colour as 16 bits
//   (LAS, value × 257) or 8 bits (E57); no normals. Both complete their headers in Finish and need
//   a regular file.
// Thread-safety: one thread at a time (it writes to one OutputFile).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/formats/e57_file_writer.hpp"
#include "engine/formats/las_file_writer.hpp"
#include "engine/formats/output_file.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt {

enum class PointFileFormat { kPly, kXyz, kPcd, kLas, kE57 };

// "ply" | "xyz" | "pcd" | "las" | "e57", or from an output file's extension (.ply, .xyz, .txt,
// .pcd, .las, .e57); kInvalidArgument otherwise.
Result<PointFileFormat> ParsePointFileFormat(std::string_view name);

struct PointFields {
  bool colour = false;                         // uchar red green blue
  bool normals = false;                        // float nx ny nz confidence
  int decimals = 5;                            // XYZ coordinates
  std::string comment = "written by asbuilt";  // PLY comment, PCD header line
  // LAS and E57: the coordinates' step and the box the points lie in (xmin ymin zmin xmax ymax
  // zmax: the range of their scaled integers).
  double quantum = 1e-4;
  std::array<double, 6> bounds{};
  // E57: the scan's name, its pose (world ← scanner, row-major; the points are in the scanner
  // frame) and, for a structured scan, its lattice (rowIndex/columnIndex).
  std::string name = "scan";
  std::array<double, 16> pose{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  std::uint32_t rows = 0, columns = 0;
  // Per-point attributes, each point's values packed in this order (type bytes × components
  // each, no padding) and handed to Point.
  std::vector<ScanAttribute> attributes;
  // A uint32 label per point (Point's `label`), named `label_name` (see the layouts above).
  bool label = false;
  std::string label_name = "label";
  // PCD: x y z as float64 (F8) instead of float32.
  bool pcd_double = false;
};

class LasFileWriter;
class E57FileWriter;

// Where the LAS point fields lie in a packed attribute record (-1: the scan has no such
// attribute, the LAS default stays), by the names and types the LAS reader gives them
// (engine/ingest/formats/las_format.hpp).
struct LasAttributeMap {
  int return_number = -1, number_of_returns = -1, classification = -1, flags = -1,
      scanner_channel = -1, scan_direction = -1, edge = -1, user_data = -1, scan_angle = -1,
      scan_angle_rank = -1, point_source_id = -1, gps_time = -1;
  // The attributes no LAS field takes, written as extra bytes: where each lies in the packed
  // record and its descriptor (a field of more than 3 components splits into `name_k`).
  struct Extra {
    std::size_t offset = 0;
    LasExtraBytes field;
  };
  std::vector<Extra> extra;
  static LasAttributeMap Of(const std::vector<ScanAttribute>& attributes);
  void Fill(const std::uint8_t* record, LasPoint& point) const;
  // The extra bytes of `record`, in `extra`'s order, into `out`.
  void ExtraBytesOf(const std::uint8_t* record, std::vector<std::uint8_t>& out) const;
};

// The attributes an E57 scan holds as the standard's own fields — returnIndex, returnCount,
// isTimeStampInvalid (Integer, the limits of their type) and timeStamp (float64) — where they lie
// in the packed record. Other attributes are not written to E57 (the standard wants an extension
// namespace for them): export them as PLY, PCD or LAS.
struct E57Extra {
  std::vector<E57ExtraField> fields;
  std::vector<std::pair<std::size_t, ChannelType>> at;  // offset, type
  static E57Extra Of(const std::vector<ScanAttribute>& attributes);
  // The values of `record`, as E57FileWriter takes them (integers, the bits of doubles).
  void Values(const std::uint8_t* record, std::vector<std::int64_t>& out) const;
};

class PointFileWriter {
 public:
  // REQUIRES: `out` outlives the writer.
  PointFileWriter(OutputFile& out, PointFileFormat format, PointFields fields);
  ~PointFileWriter();

  // The header of a file of `count` points. REQUIRES: called once, before any Point.
  // kInvalidArgument for LAS or E57 with normals, E57 with labels; kUnsupported for LAS or E57 to
  // an output that cannot be patched (standard output, a pipe).
  Status Header(std::uint64_t count);
  // One point: `rgb` (3 bytes) is read when the fields have colour, `normal` (nx ny nz
  // confidence) when they have normals, `label` when they have labels; `intensity` is 0..1;
  // `row`/`column` are its lattice cell (E57 of a structured scan); `attributes` the packed record
  // of PointFields::attributes (read when there are any).
  Status Point(const double position[3], float intensity, const std::uint8_t* rgb,
               const float* normal, std::uint32_t row = 0, std::uint32_t column = 0,
               const std::uint8_t* attributes = nullptr, std::uint32_t label = 0);
  // The largest |x − float32(x)| over the coordinates written so far as PCD float32 (0 for the
  // other formats and for pcd_double): what float32 cost this file.
  double float32_error() const { return float32_error_; }
  // Completes the file (LAS counts and bounds, E57 XML and header); nothing for the others.
  // REQUIRES: called once, after the last Point, before OutputFile::Commit.
  Status Finish();

 private:
  Status XyzLine(const double position[3], float intensity, const std::uint8_t* rgb,
                 const float* normal, std::uint32_t label);

  OutputFile& out_;
  PointFileFormat format_;
  PointFields fields_;
  std::unique_ptr<LasFileWriter> las_;
  std::unique_ptr<E57FileWriter> e57_;
  std::size_t attribute_bytes_ = 0;  // of a packed record
  LasAttributeMap las_map_;
  E57Extra e57_extra_;
  std::vector<std::int64_t> e57_values_;
  std::vector<std::uint8_t> record_;  // one PLY/PCD record
  double float32_error_ = 0;
};

}  // namespace asbuilt
