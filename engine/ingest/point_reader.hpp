// PointReader: the common face of the readers of point-cloud formats (PLY, PCD, XYZ text), and
// the TBB pipeline that runs one pass over a reader.
//
// Owns: what a reader reports about its file (CloudHeader), a decoded run of points
// (PointBatch), and ForEachBatch: read raw chunks (serial) → decode them (parallel, plus the
// caller's per-point work) → hand them to the caller in file order (serial), with a bounded number
// of chunks in flight, so a pass over any file runs in bounded memory; chunks and batches are
// reused, so a pass allocates their memory once.
// Readers report bad input as kBadInput "name: line N: ..." (text) or "name: byte B: ..." (binary).
// Thread-safety: ReadChunk/Rewind from one thread at a time; ParseChunk from any number at once.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

struct CloudHeader {
  std::uint64_t points = 0;             // declared point count (0 when the format has none: XYZ)
  std::uint32_t width = 0, height = 0;  // an organized cloud's lattice (height > 1)
  bool organized = false;
  bool has_intensity = false;
  // Intensity of an integer type arrives divided by its type's maximum (so 0..1); a float
  // intensity arrives as stored and the ingest decides its scale from the values.
  bool intensity_is_float = false;
  bool has_colour = false;
  std::optional<std::array<double, 16>> viewpoint;  // sensor pose (row-major world ← sensor)
  // The viewpoint is no sensor position but the centre of the header's bounds (LAS).
  bool viewpoint_from_bounds = false;
  // The points are in the viewpoint's (sensor) frame already, not in the world frame (E57).
  bool sensor_frame = false;
  // Every point names its own cell of a width × height lattice (PointBatch::grid_column and
  // grid_row), in any order: an E57 structured scan.
  bool indexed = false;
};

// Raw bytes of a run of consecutive points, as the reader's serial stage cuts them.
struct RawChunk {
  std::string bytes;
  std::uint64_t first_index = 0;  // index in the file of the chunk's first point
  std::uint64_t count = 0;        // points in the chunk (text: lines, blank lines included)
  std::uint64_t first_line = 0;   // text formats: line number of the first line
  std::uint64_t first_offset = 0, end_offset = 0;  // byte range in the file
};

// Decoded points, structure of arrays, plus room for the per-point work of a pass.
struct PointBatch {
  std::vector<double> xyz;          // 3 per point, in the file's frame
  std::vector<float> intensity;     // see CloudHeader::intensity_is_float; 0.5 when absent
  std::vector<std::uint8_t> rgb;    // 3 per point when the cloud has colour
  std::vector<std::uint8_t> valid;  // 0: no return (a NaN point of a PCD cloud)
  std::vector<std::uint32_t> grid_column, grid_row;  // CloudHeader::indexed: each point's cell
  std::uint64_t first_index = 0;                     // RawChunk::first_index
  std::uint64_t end_offset = 0;                      // RawChunk::end_offset
  // Scratch of the pass (filled by its parallel callback).
  std::vector<std::int64_t> q;              // quantised scanner-frame coordinates, 3 per point
  std::vector<std::uint32_t> cells;         // per point
  std::vector<std::uint8_t> records;        // spill records, grouped
  std::vector<std::size_t> record_offsets;  // start of each group's records in `records`
  std::size_t size() const { return valid.size(); }
  // Empties the decoded vectors (not the scratch q and cells, which each pass resizes) but keeps
  // their memory, so a pass that reuses batches allocates once.
  void Clear();
};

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
  // Indexed readers: while on, ParseChunk fills only `valid`, `grid_column` and `grid_row` (a
  // cheap pass that finds the order of the cells). Returns false when the reader cannot.
  virtual bool SetIndicesOnly(bool /*on*/) { return false; }
  // Bytes the reader itself holds for the whole ingest (a binary_compressed PCD's unpacked
  // data), which the binning's grid budget leaves to it.
  virtual std::uint64_t resident_bytes() const { return 0; }

 protected:
  CloudHeader header_;
};

struct PassOptions {
  unsigned threads = 2;
  std::size_t chunk_bytes = 4u << 20;
  const std::atomic<bool>* cancel = nullptr;  // stops the pass early (no error by itself)
};

// One pass over `reader` from its current position: `parallel` runs on each decoded batch on any
// thread, `serial` on each batch in file order. The first error (in file order for errors of the
// reader and of `parallel`) ends the pass and is returned.
Status ForEachBatch(PointReader& reader, const PassOptions& options,
                    const std::function<Status(PointBatch&)>& parallel,
                    const std::function<Status(PointBatch&)>& serial);

}  // namespace asbuilt
