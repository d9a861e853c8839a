#include "tests/support/ptx_fixture.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <random>
#include <stdexcept>

namespace asbuilt::testing {

std::vector<PtxPoint> MakePtxPoints(const PtxScanSpec& spec) {
  std::mt19937 rng(spec.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<PtxPoint> points;
  points.reserve(std::size_t{spec.columns} * spec.rows);
  for (std::uint32_t c = 0; c < spec.columns; ++c) {
    const double azimuth = -std::numbers::pi + 2 * std::numbers::pi * (c + 0.5) / spec.columns;
    for (std::uint32_t r = 0; r < spec.rows; ++r) {
      PtxPoint p{};
      p.returned = unit(rng) >= spec.no_return_fraction;
      const double zenith = 0.2 + 2.7 * (r + 0.5) / spec.rows;
      const double range = 3.0 + 2.0 * std::sin(3 * azimuth) + 0.001 * unit(rng);
      if (p.returned) {
        p.x = range * std::cos(azimuth) * std::sin(zenith);
        p.y = range * std::sin(azimuth) * std::sin(zenith);
        p.z = range * std::cos(zenith);
        p.intensity = static_cast<float>(std::round(unit(rng) * 1e6) / 1e6);
        p.r = static_cast<std::uint8_t>(rng());
        p.g = static_cast<std::uint8_t>(rng());
        p.b = static_cast<std::uint8_t>(rng());
      }
      points.push_back(p);
    }
  }
  return points;
}

std::string PtxText(const PtxScanSpec& spec, const std::vector<PtxPoint>& points) {
  std::string text = std::to_string(spec.columns) + "\n" + std::to_string(spec.rows) + "\n";
  char line[200];
  const auto& m = spec.pose;
  std::snprintf(line, sizeof line, "%.6f %.6f %.6f\n", m[3], m[7], m[11]);
  text += line;
  for (int axis = 0; axis < 3; ++axis) {
    std::snprintf(line, sizeof line, "%.6f %.6f %.6f\n", m[axis], m[4 + axis], m[8 + axis]);
    text += line;
  }
  for (int j = 0; j < 4; ++j) {  // printed row j = column j of the matrix
    std::snprintf(line, sizeof line, "%.17g %.17g %.17g %.17g\n", m[j], m[4 + j], m[8 + j],
                  m[12 + j]);
    text += line;
  }
  for (const PtxPoint& p : points) {
    if (!p.returned)
      std::snprintf(line, sizeof line, spec.colour ? "0 0 0 0.5 0 0 0\n" : "0 0 0 0.5\n");
    else if (spec.colour)
      std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f %d %d %d\n", p.x, p.y, p.z, p.intensity,
                    p.r, p.g, p.b);
    else
      std::snprintf(line, sizeof line, "%.6f %.6f %.6f %.6f\n", p.x, p.y, p.z, p.intensity);
    text += line;
  }
  return text;
}

void WritePtxFile(const std::string& path, const std::vector<PtxScanSpec>& scans) {
  std::ofstream out(path, std::ios::binary);
  for (const PtxScanSpec& spec : scans)
    out << PtxText(spec, MakePtxPoints(spec));
  if (!out) throw std::runtime_error("cannot write " + path);
}

}  // namespace asbuilt::testing
