// BandUnit: one finished piece of a scan's output on its way to the archive: columns
// [first_column, end_column) of a band of cells (all the band's rows), closed in order by a sink,
// cut into tiles and encoded on any thread, committed in the same order.
// Thread-safety: a value handed from stage to stage; the band is shared read-only.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>

#include "engine/ingest/pipeline/cell_band.hpp"
#include "engine/ingest/pipeline/scan_writer.hpp"
#include "storage/archive_meta.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct BandUnit {
  // Columns [first_column, end_column) of `band`.
  static BandUnit Of(std::shared_ptr<const CellBand> band, std::uint32_t first_column,
                     std::uint32_t end_column) {
    BandUnit unit;
    unit.end_row = band->end_row();
    unit.band = std::move(band);
    unit.first_column = first_column;
    unit.end_column = end_column;
    return unit;
  }

  std::shared_ptr<const CellBand> band;  // dropped once cut
  std::uint32_t first_column = 0, end_column = 0, end_row = 0;
  std::uint64_t line = 0;          // text input: the line that messages about it name (0: none)
  std::optional<ResumeMark> mark;  // resumable scans: where reading resumes after it
  // Filled on the way:
  ScanStats stats;  // of its stored points, and its empty cells as no-returns
  EncodedBand encoded;
  Status status;
};

}  // namespace asbuilt
