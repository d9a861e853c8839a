// XYZ / TXT / CSV point text: one point per line, `x y z [intensity] [r g b]`.
//
// The delimiter is detected from the first non-blank line: ',' if it has one, else ';', else runs
// of spaces and tabs. That first line may be a header of column names (any field that is not a
// number makes it one): x, y, z, intensity (also i, scalar_intensity, reflectance), r/red,
// g/green, b/blue are recognised, other columns are ignored. Without a header the line's count
// says what the columns are: 3, 4, 6 or 7 numbers, and every line must have the same count.
// Blank lines and comments ('#', "//") are skipped. NaN/Inf, a non-number, a wrong field count or
// a colour outside the integers 0..255 is kBadInput naming file and line. Intensity is handed on
// as written (CloudHeader::intensity_is_float).
// Thread-safety: see PointReader.
#pragma once

#include <memory>
#include <string>

#include "engine/ingest/formats/point_reader.hpp"

namespace asbuilt {

// `path` is opened, `name` is how messages call it.
Result<std::unique_ptr<PointReader>> OpenXyzReader(const std::string& path,
                                                   const std::string& name);

}  // namespace asbuilt
