// Leica PTX: header and point lines.
//
// A PTX file holds one or more scans, each a 10-line header — columns, rows, scanner position,
// three scanner axes, then a 4 × 4 matrix whose last printed row is the translation (the
// transpose of the column-vector matrix world ← scanner) — followed by columns × rows point lines
// `x y z intensity [r g b]`, column by column, in the scanner frame. `0 0 0 ...` is a cell with no
// return. Readers are liberal (3-, 4-, 6- or 7-token lines, intensities outside 0..1 handed on for
// the ingest to clamp and count, CRLF, no final newline) and exact in what they report: every
// error names the file and line. ptx_reader.hpp makes scans of them.
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "engine/ingest/formats/point_reader.hpp"
#include "engine/ingest/sources/text_source.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct PtxHeader {
  std::uint32_t columns = 0, rows = 0;
  std::array<double, 3> position{};
  std::array<double, 9> axes{};
  std::array<double, 16> pose{};  // row-major world ← scanner (column vectors)
  std::uint64_t line = 0;         // line number of the header's first line
};

// Reads the next header from `source`. kBadInput naming file:line for anything malformed,
// including a grid over 2^31 cells or non-finite numbers.
Status ReadPtxHeader(TextSource& source, PtxHeader& header);

// Parses every line of `text` (whole lines; `first_line` is the number of the first) into `points`
// (cleared first): x y z, intensity as written (0.5 when the line has none), r g b (0 0 0 when it
// has none; PointBatch::with_colour counts the lines that have them), valid 0 for a no-return
// cell. kBadInput "path: line N: ..." for a token that is not a number, NaN/Inf, a wrong token
// count or a colour outside 0..255. `lines`: how many lines `text` holds, when known (the arrays
// are sized for them; else from the bytes).
Status ParsePtxPoints(std::string_view text, std::uint64_t first_line, const std::string& path,
                      PointBatch& points, std::size_t lines = 0);

}  // namespace asbuilt
