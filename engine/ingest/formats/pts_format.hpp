// Leica PTS point text: blocks of points, each a line with its point count followed by that many
// lines `x y z intensity [r g b]` (also read: `x y z` and `x y z r g b`, as XYZ counts them).
//
// A file is one scan (PTS has no scanner position or pose: its points are binned around
// `--origin` as any unstructured cloud); its blocks follow one another, each count line
// checked against the records that follow it. A count that disagrees with them is no error when
// the records themselves are valid: the reader counts such blocks and says so (notes()). Every
// record line has the field count of the first; a non-number, NaN/Inf, a wrong field count or a
// colour outside the integers 0..255 is kBadInput naming file:line and what is wrong (the text
// shown escaped, sources/text_numbers.hpp ShownText). Blank lines and comments are skipped.
// Intensity: Leica writes it as an integer -2048..2047; the reader hands on (I + 2048) / 4095
// (0..1, as the readers of integer intensities do, so -2048 is 0 and 2047 full scale; a value
// outside that range is clamped and counted by the ingest) and keeps the value as written in
// the attribute `pts_intensity` (float32, so a non-integer intensity is kept too).
// Thread-safety: see PointReader (the count check runs in the serial ReadChunk).
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "engine/ingest/formats/point_reader.hpp"

namespace asbuilt {

// `path` is opened, `name` is how messages call it.
Result<std::unique_ptr<PointReader>> OpenPtsReader(const std::string& path,
                                                   const std::string& name);

// True when `line` is a PTS count line: one unsigned integer and nothing else but blanks.
bool IsPtsCountLine(std::string_view line, std::uint64_t* count = nullptr);

}  // namespace asbuilt
