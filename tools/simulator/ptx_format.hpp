// PTX text as Leica writes it, produced fast (std::to_chars on integers, no iostreams/printf).
//
// Layout of one scan:
//   columns
//   rows
//   sx sy sz              scanner position in the world
//   xx xy xz              scanner x axis in the world (column 0 of the world ← scanner rotation)
//   yx yy yz              scanner y axis
//   zx zy zz              scanner z axis
//   xx xy xz 0            4 × 4 world ← scanner transform, transposed as Leica stores it: a row
//   yx yy yz 0            vector [x y z 1] times this matrix is the world point, so the first
//   zx zy zz 0            three rows repeat the axes and the last row holds the translation
//   sx sy sz 1
//   x y z intensity       columns·rows point lines, column by column (cell (c, r) is line
//   ...                   c·rows + r), in the scanner frame; "0 0 0 0.5" for a cell with no return
// Coordinates carry 5 decimals (0.01 mm), intensity 4.
// Owns: the header text and the point-line formatting. Thread-safety: pure functions.
#pragma once

#include <string>

#include "tools/simulator/scene.hpp"

namespace asbuilt::sim {

inline constexpr int kPtxCoordinateDecimals = 5;
inline constexpr int kPtxIntensityDecimals = 4;
// Upper bound of the bytes one point line takes (four numbers of at most 26 characters).
inline constexpr std::size_t kPtxMaxLineBytes = 112;
inline constexpr const char kPtxNoReturnLine[] = "0 0 0 0.5\n";

// `value` in fixed notation with `decimals` (≤ 9) digits after the point, rounded half away from
// zero; "-0" is never produced. Values beyond ±1e9 fall back to shortest round-trip notation.
// Writes at most 26 characters and returns the end.
char* AppendFixed(char* out, double value, int decimals);

// "x y z intensity\n" for a returned cell.
char* AppendPointLine(char* out, double x, double y, double z, double intensity);

// The 10 header lines of `station`'s scan.
std::string PtxHeader(const Station& station);

}  // namespace asbuilt::sim
