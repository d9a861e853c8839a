// The industrial-standard catalogue (seed 000 §5.2) and snapping a fitted size to it.
//
// Owns: parsing the CSV tables of algorithms/standards/ (compiled into the library) into pipe
// sizes, fittings and flanges, in metres, and the nearest standard pipe to a fitted diameter.
// The tables are parsed once, on first use; a malformed table is reported with its file and line.
// Thread-safety: Standards() is safe from any thread (parsed once); the catalogue is immutable.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

enum class PipeFamily { kAsme, kJis };
// "ansi" | "asme" → ASME B36.10M/B36.19M; "jis" → JIS G 3452/G 3454.
Result<PipeFamily> ParsePipeFamily(std::string_view name);

struct PipeSize {
  std::string standard;                           // "ASME B36.10M", "JIS G 3452"
  std::string name;                               // "NPS 8", "200A"
  double outer_diameter = 0, wall_thickness = 0;  // metres (STD wall, SGP wall)
};

struct FittingSize {  // ASME B16.9, by NPS
  std::string name;   // "NPS 8"
  double elbow_long_radius = 0, elbow_short_radius = 0, tee_centre_to_end = 0,
         reducer_length = 0;  // metres
};

struct FlangeSize {
  std::string standard, rating, size;  // "ASME B16.5", "150", "NPS 8" | "JIS B 2220", "10K", "200A"
  double outer_diameter = 0, thickness = 0;  // metres
};

struct StandardsCatalogue {
  std::vector<PipeSize> asme_pipes, jis_pipes;  // ascending diameter
  std::vector<FittingSize> fittings;
  std::vector<FlangeSize> flanges;
  std::span<const PipeSize> Pipes(PipeFamily family) const {
    return family == PipeFamily::kAsme ? asme_pipes : jis_pipes;
  }
};

// The catalogue built into this library. kCorruption naming file and line if a table is
// malformed (a build-time mistake, reported rather than asserted).
Result<const StandardsCatalogue*> Standards();

// Parses one table (the CSV text of `name`) into `catalogue`; exposed for tests of the parser.
Status ParseStandardsTable(std::string_view name, std::string_view text,
                           StandardsCatalogue& catalogue);

// The pipe whose outside diameter is nearest `outer_diameter`, when within `tolerance` (metres).
std::optional<PipeSize> NearestPipe(std::span<const PipeSize> pipes, double outer_diameter,
                                    double tolerance);

}  // namespace asbuilt
