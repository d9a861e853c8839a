// A small E57 writer for tests and benchmarks (not shipped in the CLI): files with several
// scans, cartesian (float, double, scaled integer) or spherical coordinates, invalid states,
// integer or float intensity, colour, structured rowIndex/columnIndex lattices in any order, and
// images2D entries with blobs. Points come from a callback, so files of any size stream to disk
// in bounded memory (pages are written with their CRC-32C as they fill).
// Bytestreams are continuous bit streams cut into data packets at byte boundaries, as
// libE57Format writes them (records and packets do not line up); `one_stream_per_packet` lays
// the streams out unevenly instead (each packet carries the pending bytes of one stream only),
// which a reader with a single cursor for all streams would mishandle.
// Thread-safety: a function; reentrant.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace asbuilt::testing {

struct E57TestPoint {
  double a = 0, b = 0, c = 0;  // x y z, or range azimuth elevation (spherical)
  double intensity = 0;
  std::array<std::uint16_t, 3> rgb{0, 0, 0};
  std::int64_t row = 0, column = 0;
  int invalid = 0;  // cartesianInvalidState / sphericalInvalidState
  double return_index = 0, return_count = 1, time_stamp = 0;  // E57TestScan::returns
};

enum class E57Coordinates { kFloat, kDouble, kScaledInteger, kSpherical };

struct E57TestScan {
  std::string name = "scan", guid;             // guid: "{scan-<index>}" when empty
  std::array<double, 4> rotation{1, 0, 0, 0};  // w x y z
  std::array<double, 3> translation{0, 0, 0};
  bool pose = true;
  E57Coordinates coordinates = E57Coordinates::kFloat;
  double scale = 1e-4;               // kScaledInteger
  std::int64_t raw_limit = 1 << 20;  // kScaledInteger: raw values in [-limit, limit]
  // Intensity: integer 0..intensity_max with intensityLimits, or a float without limits.
  bool intensity = true, float_intensity = false;
  std::int64_t intensity_max = 4095;
  bool colour = false;
  bool invalid_state = false;
  bool returns = false;  // returnIndex 0..3, returnCount 1..4, timeStamp (double)
  // Structured: rowIndex / columnIndex fields and indexBounds of rows × columns.
  std::uint32_t rows = 0, columns = 0;
  bool index_bounds = true;
  std::uint64_t records = 0;
  std::function<E57TestPoint(std::uint64_t)> point;  // record i
  std::uint32_t packet_records = 1000;
  bool one_stream_per_packet = false;
};

struct E57TestImage {
  std::string name, representation = "pinhole", encoding = "jpeg";
  std::string associated_scan_guid;
  std::uint64_t width = 0, height = 0;
  std::string bytes;  // the blob
  std::string guid = "{image}";
  std::vector<double> pose = {};  // rotation w x y z, translation x y z; empty: no pose
  std::vector<std::pair<std::string, double>> parameters = {};  // Float children of it
  std::uint8_t section_id = 0;  // of its blob section (0: a blob; anything else is bad input)
};

// Writes the file; throws std::runtime_error on an I/O failure.
void WriteE57File(const std::string& path, const std::vector<E57TestScan>& scans,
                  const std::vector<E57TestImage>& images = {});

}  // namespace asbuilt::testing
