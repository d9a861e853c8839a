// The per-cell ground-truth side file of a simulation (`asbuilt simulate --labels FILE`).
//
// Layout, all integers little-endian:
//   offset 0   8 bytes  magic "ASBLABEL"
//   offset 8   u32      format version (1)
//   offset 12  u32      station count S
//   then S times:       u32 columns, u32 rows, columns·rows int32 labels in PTX order (column
//                       by column; cell (c, r) is label c·rows + r)
// A label is the object id of the true hit (its index in the truth JSON's "objects"), or-ed with
// bit 30 for an outlier and bit 29 for a mixed pixel; -1 is a cell with no return.
// Owns: the encoder used by the simulator and a whole-file reader for tests and checks.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt::sim {

inline constexpr char kLabelsMagic[8] = {'A', 'S', 'B', 'L', 'A', 'B', 'E', 'L'};
inline constexpr std::uint32_t kLabelsVersion = 1;

void AppendU32(std::string& out, std::uint32_t value);
void AppendLabels(std::string& out, const std::int32_t* labels, std::size_t count);
std::string LabelsFileHeader(std::uint32_t station_count);
std::string LabelsStationHeader(std::uint32_t columns, std::uint32_t rows);

struct LabelsScan {
  std::uint32_t columns = 0;
  std::uint32_t rows = 0;
  std::vector<std::int32_t> labels;  // PTX order
};

// Reads a whole labels file into memory (meant for tests and small scans); kBadInput/kCorruption
// name the file and what is wrong.
Result<std::vector<LabelsScan>> ReadLabelsFile(const std::string& path);

}  // namespace asbuilt::sim
