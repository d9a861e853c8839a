// Everything a point reader hands out, gathered into one batch, for the format readers' tests:
// the header, every record's coordinates, intensity, colour and validity in file order, and the
// status the pass ended with, and the reader's notes.
// Thread-safety: one call per reader.
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "engine/ingest/formats/point_reader.hpp"
#include "storage/status.hpp"

namespace asbuilt::testing {

struct ReaderContents {
  Status status;
  CloudHeader header;
  PointBatch all;
  std::vector<std::string> notes;  // the reader's notes() after the last pass
};

// Reads `reader` to its end in chunks of `chunk_bytes` (small: many chunks), `passes` times
// with a Rewind between (as ingest reads a cloud twice; each pass must give the same records),
// keeping the last pass. A reader that failed to open gives its status.
ReaderContents ReadEveryRecord(Result<std::unique_ptr<PointReader>> reader, std::size_t chunk_bytes,
                               int passes = 1);

}  // namespace asbuilt::testing
