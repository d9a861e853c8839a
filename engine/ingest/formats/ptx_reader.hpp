// PtxFile: the scans of a PTX file or stream (ptx_format.hpp), each handed out as a PointReader
// of a column-major lattice, read as the file goes: a stream (standard input) is read once, front
// to back, with no copy on disk.
//
// Owns: the order of a PTX file — header, columns × rows point lines, the next header — and the
// cutting of a scan's lines into chunks that never straddle a band of `band_columns` columns, so
// every band ends at a chunk's end, where the ingest ledger can record a reading position; and
// resuming a scan at a band boundary (the source positioned there, the header and the colour
// decision as the ledger saved them).
// A scan's reader says colour_from_first_batch (a scan has colour when the lines of its first
// chunk carry r g b) unless it is resumed, when the ledger's decision stands.
// Thread-safety: one thread at a time for the file and for ReadChunk; ParseChunk from any number
// of threads at once.
#pragma once

#include <cstdint>
#include <memory>

#include "engine/ingest/formats/point_reader.hpp"
#include "engine/ingest/formats/ptx_format.hpp"
#include "engine/ingest/sources/text_source.hpp"

namespace asbuilt {

class PtxFile {
 public:
  // `source` (not owned) at the start of a scan's header, or inside a scan to be resumed.
  PtxFile(TextSource& source, std::uint32_t band_columns)
      : source_(source), band_columns_(band_columns) {}

  // The reader of the next scan, its header read; nullptr when only blank lines remain (the
  // source is then at the end of the file). kBadInput naming file and line for a bad header.
  Result<std::unique_ptr<PointReader>> NextScan();
  // The reader of a scan resumed at column `next_column` (a multiple of band_columns), the source
  // positioned at that column's first line.
  std::unique_ptr<PointReader> ResumeScan(const PtxHeader& header, std::uint32_t next_column,
                                          bool has_colour);

  // The header of the scan of the last reader handed out.
  const PtxHeader& header() const { return header_; }
  TextSource& source() { return source_; }

 private:
  TextSource& source_;
  std::uint32_t band_columns_;
  PtxHeader header_;
};

}  // namespace asbuilt
