// A scan of analytic surfaces with exact truth, for the algorithm tests: a scanner at the origin
// inside a vertical cylinder wall (radius 6 m), above a floor plane (z = −1.5 m), with a
// horizontal pipe (radius 0.4 m, axis along y at x = −3, z = 0) in front of the wall across the
// azimuth wrap (azimuth ±π). Range noise, outliers and mixed pixels at depth edges as a
// phase-based scanner produces them (seed 000 §4.1). Thread-safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "storage/archive_meta.hpp"
#include "storage/layer_tile.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt::testing {

enum Surface : int { kNoSurface = -1, kFloor = 0, kWall = 1, kPipe = 2 };

struct AnalyticScanSpec {
  std::uint32_t columns = 360, rows = 120;
  double zenith_min = 0.70, zenith_max = 2.45;  // radians
  double noise = 0.001;                         // range σ, metres
  double outlier_probability = 0.0;             // range uniform in [0.6, 10] m
  double mixed_probability = 0.0;               // at the pipe's silhouette
  std::uint32_t seed = 1;
};

struct AnalyticCell {
  bool returned = false;
  int surface = kNoSurface;  // the surface the beam's centre hits
  bool outlier = false, mixed = false;
  std::array<double, 3> measured{}, truth{};  // truth: the exact hit
};

// Cells in PTX order (column by column): index column·rows + row.
std::vector<AnalyticCell> MakeAnalyticScan(const AnalyticScanSpec& spec);
// Writes the scan as PTX and ingests it into `archive` with tile size `tile`.
void IngestAnalyticScan(const std::string& ptx, const std::string& archive,
                        const AnalyticScanSpec& spec, const std::vector<AnalyticCell>& cells,
                        std::uint32_t tile);

// Distance from p to the nearest of the three surfaces.
double DistanceToSurfaces(const std::array<double, 3>& p);
// The unit normal of `surface` at its point p, facing the scanner.
std::array<double, 3> TrueNormal(int surface, const std::array<double, 3>& p);

// Per cell (PTX order) of scan 0: the stored point and the values of `layer`'s channel `channel`
// (components per point, any element type as float); `present` false where the cell has no point.
struct LayerCells {
  std::vector<bool> present;
  std::vector<std::array<double, 3>> points;
  std::vector<std::uint8_t> point_flags;
  std::vector<float> values;        // components × cells
  std::vector<std::uint8_t> flags;  // the layer's "flags" channel when it has one
  std::uint32_t components = 0;
};
LayerCells ReadLayerCells(const std::string& archive, std::string_view layer,
                          std::string_view channel);

}  // namespace asbuilt::testing
