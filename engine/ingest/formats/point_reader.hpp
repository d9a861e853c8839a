// PointReader: the common face of the readers of every scan format (PTX, PLY, PCD, XYZ text, LAS,
// E57): one reader per scan, run by the ingest pipeline's passes (pipeline/reader_pass.hpp).
//
// Owns: what a reader reports about its scan (CloudHeader: count, lattice, attributes, pose), the
// raw chunks its serial stage cuts (RawChunk) and a decoded run of points (PointBatch). A reader
// hands on what the file holds, normalised (coordinates in the file's frame, intensity 0..1 or as
// stored, 8-bit colour); the pipeline decides frames, cells and storage.
// Readers report bad input as kBadInput "name: line N: ..." (text) or "name: byte B: ..." (binary).
// Thread-safety: ReadChunk/Rewind from one thread at a time; ParseChunk from any number at once.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/ingest/formats/point_attributes.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// How a scan's points map to a lattice of width × height cells, if they do.
enum class Lattice {
  kNone,         // unstructured: binned into an angular grid around the scan's origin
  kRowMajor,     // point i is cell (i mod width, i / width): an organized PCD cloud
  kColumnMajor,  // point i is cell (i / height, i mod height): a PTX scan
  kIndexed,      // every point names its cell (PointBatch::grid_column, grid_row): E57 structured
};

struct CloudHeader {
  std::uint64_t points = 0;  // declared point count (0 when the format has none: XYZ)
  Lattice lattice = Lattice::kNone;
  std::uint32_t width = 0, height = 0;  // the lattice's
  std::uint64_t line = 0;               // text formats with a header per scan (PTX): its first line
  bool has_intensity = false;
  // Intensity of an integer type arrives divided by its type's maximum (so 0..1); a float
  // intensity arrives as stored and the ingest decides its scale from the values.
  bool intensity_is_float = false;
  bool has_colour = false;
  // PTX: whether the scan has colour is decided by its first batch (PointBatch::with_colour).
  bool colour_from_first_batch = false;
  std::optional<std::array<double, 16>> viewpoint;  // sensor pose (row-major world ← sensor)
  // The viewpoint is no sensor position but the centre of the header's bounds (LAS).
  bool viewpoint_from_bounds = false;
  // The points are in the viewpoint's (sensor) frame already, not in the world frame (E57, PTX).
  bool sensor_frame = false;
  // What a record with PointBatch::valid 0 is, as ingest reports it ("no return", ...).
  std::string invalid_reason = "invalid";
  // The per-point attributes each record carries into PointBatch::attributes (none: empty).
  AttributeLayout attributes;
  // Fields of the file that are not kept, with why ("PLY property 'list': a list"), for the
  // ingest output: nothing is dropped silently.
  std::vector<std::string> not_kept;

  bool structured() const { return lattice != Lattice::kNone; }
};

// Raw bytes of a run of consecutive points, as the reader's serial stage cuts them.
struct RawChunk {
  std::string bytes;
  std::uint64_t first_index = 0;  // index in the file of the chunk's first point
  std::uint64_t count = 0;        // points in the chunk (text: lines, blank lines included)
  std::uint64_t first_line = 0;   // text formats: line number of the first line
  std::uint64_t end_line = 0;     // text formats: line number of the last line
  std::uint64_t first_offset = 0, end_offset = 0;  // byte range in the file
};

// Decoded points, structure of arrays, plus room for the per-point work of a pass.
struct PointBatch {
  std::vector<double> xyz;          // 3 per point, in the file's frame
  std::vector<float> intensity;     // see CloudHeader::intensity_is_float; 0.5 when absent
  std::vector<std::uint8_t> rgb;    // 3 per point when the cloud has colour
  std::vector<std::uint8_t> valid;  // 0: not a point (CloudHeader::invalid_reason says why)
  std::vector<std::uint32_t> grid_column, grid_row;  // Lattice::kIndexed: each point's cell
  // CloudHeader::attributes.record_bytes() per point when the scan has attributes.
  std::vector<std::uint8_t> attributes;
  std::uint64_t with_colour = 0;  // points that carried a colour (PTX: lines with r g b)
  // RawChunk's first_index, end_offset, first_line and end_line (set by the pass).
  std::uint64_t first_index = 0, end_offset = 0, first_line = 0, end_line = 0;
  // Scratch of the pass (filled by its parallel stage).
  std::vector<std::int64_t> q;              // quantised scanner-frame coordinates, 3 per point
  std::vector<std::uint16_t> levels;        // stored 16-bit intensity, per point
  std::uint64_t clamped = 0;                // intensities clamped to 0..1 into `levels`
  std::vector<std::uint32_t> cells;         // per point
  std::vector<std::uint8_t> records;        // spill records, grouped
  std::vector<std::size_t> record_offsets;  // start of each group's records in `records`
  std::size_t size() const { return valid.size(); }
  // Empties the decoded vectors (not the scratch q and cells, which each pass resizes) but keeps
  // their memory, so a pass that reuses batches allocates once.
  void Clear();
};

// A sensor's pose (row-major world ← sensor) from its rotation as a quaternion w x y z (unit
// length; the caller normalises one that is not) and its translation: how a reader states
// CloudHeader::viewpoint from a PCD VIEWPOINT or an E57 pose.
std::array<double, 16> PoseFromQuaternion(double w, double x, double y, double z,
                                          const std::array<double, 3>& translation);

class PointReader {
 public:
  virtual ~PointReader() = default;
  const CloudHeader& header() const { return header_; }
  // Next run of about `max_bytes`; false once the points are exhausted (after checking that
  // what follows them agrees with the header).
  virtual Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) = 0;
  virtual Status ParseChunk(const RawChunk& chunk, PointBatch& out) const = 0;
  // Back to the first point, for another pass.
  virtual Status Rewind() = 0;
  // Bytes of the file that a pass reads (for progress).
  virtual std::uint64_t data_bytes() const = 0;
  // The file offset those bytes start at: a pass's RawChunk end offsets run from here to at most
  // data_offset() + data_bytes() (pipeline/reader_pass.hpp ByteProgress).
  virtual std::uint64_t data_offset() const { return 0; }
  // What the reader found that the user should know and that is no error (a PTS count line that
  // disagrees with its points, a stray LASzip record), for the ingest output; valid once a pass
  // has ended.
  virtual std::vector<std::string> notes() const { return {}; }
  // Indexed readers: while on, ParseChunk fills only `valid`, `grid_column` and `grid_row` (a
  // cheap pass that finds the order of the cells). Returns false when the reader cannot.
  virtual bool SetIndicesOnly(bool /*on*/) { return false; }
  // Bytes the reader itself holds for the whole ingest (a binary_compressed PCD's unpacked
  // data), which the binning's grid budget leaves to it.
  virtual std::uint64_t resident_bytes() const { return 0; }

 protected:
  CloudHeader header_;
};

}  // namespace asbuilt
