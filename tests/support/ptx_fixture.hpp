// Synthetic PTX files with known content, for ingest tests that need more than the real
// fixtures: a lattice of points on a sphere of varying radius around the scanner, some cells
// without a return, optional colour, a given pose. Thread-safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace asbuilt::testing {

struct PtxScanSpec {
  std::uint32_t columns = 40, rows = 30;
  std::uint32_t seed = 1;
  bool colour = false;
  double no_return_fraction = 0.1;
  // Row-major world ← scanner; written to the file transposed, as PTX does.
  std::array<double, 16> pose{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
};

struct PtxPoint {
  double x, y, z;
  float intensity;
  std::uint8_t r, g, b;
  bool returned;
};

// The points of a scan in file order (column by column), and the text of its PTX block.
std::vector<PtxPoint> MakePtxPoints(const PtxScanSpec& spec);
std::string PtxText(const PtxScanSpec& spec, const std::vector<PtxPoint>& points);

// Writes the scans one after the other into `path`.
void WritePtxFile(const std::string& path, const std::vector<PtxScanSpec>& scans);

}  // namespace asbuilt::testing
