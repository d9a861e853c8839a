// An independent E57 reader for tests: it reads a file by ASTM E2807's rules without the repo's
// ingest reader — every page's CRC-32C (computed bit by bit here, §6), the file header (§6),
// the XML section parsed with pugixml (§8-9: e57Root, data3D, pose, indexBounds, cartesianBounds,
// intensityLimits, colorLimits, points), each CompressedVector binary section's header (§9.9-9.11:
// section id 1, zero reserved bytes, a logical length that is a multiple of 4) and data packets
// (§9.9-9.11: type 1, length a multiple of 4, one buffer per prototype field, buffers inside the
// packet), and the bit-pack codec (§9.11) decoding every field of every record, each value
// within its prototype's minimum and maximum.
// Thread-safety: a function; reentrant.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace asbuilt::testing {

struct E57TestField {
  std::string name, type;  // Integer, ScaledInteger, Float
  double minimum = 0, maximum = 0, scale = 1, offset = 0;
  bool single = false;  // Float precision="single"
};

struct E57TestData3D {
  std::string guid, name;
  bool has_pose = false;
  std::array<double, 4> rotation{1, 0, 0, 0};  // w x y z
  std::array<double, 3> translation{0, 0, 0};
  std::optional<std::array<std::int64_t, 4>> index_bounds;  // row min, max, column min, max
  std::optional<std::array<double, 6>> cartesian_bounds;    // x min, max, y ..., z ...
  std::optional<std::array<double, 2>> intensity_limits;
  std::optional<std::array<double, 6>> colour_limits;  // red min, max, green ..., blue ...
  std::uint64_t file_offset = 0, record_count = 0;
  std::vector<E57TestField> prototype;
  std::map<std::string, std::vector<double>> values;  // field → its value in every record
};

struct E57TestFile {
  std::uint32_t major = 0, minor = 0;
  std::uint64_t physical_length = 0, xml_offset = 0, xml_length = 0, page_size = 0;
  std::uint64_t pages = 0;
  std::string guid, format_name;
  std::vector<E57TestData3D> scans;
};

// The file at `path`; throws std::runtime_error naming the rule it breaks.
E57TestFile ReadE57ForTest(const std::string& path);

}  // namespace asbuilt::testing
