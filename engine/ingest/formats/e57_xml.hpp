// E57 XML section (ASTM E2807 §8–9): the document tree that describes a file's scans and images,
// parsed with pugixml into the few things ingest needs.
//
// Owns: checking that the XML matches the standard where ingest depends on it (root e57Root of
// type Structure with formatName, guid, versionMajor 1 and versionMinor; every element typed;
// Integer/Float/ScaledInteger values and attributes that parse and lie within their limits;
// data3D entries with a guid and a `points` CompressedVector with fileOffset, recordCount, a
// Structure prototype of Integer / ScaledInteger / Float / String terminals and no codecs other
// than the default bit-pack codec), and turning it into E57Document: per data3D scan its name,
// pose (unit quaternion w x y z + translation; normalised when slightly off), the prototype's
// fields in bytestream order, index bounds, intensity and colour limits, cartesian bounds; per
// images2D entry its name, guid, associated scan, pose, representation with its numbers, size
// and the blob that holds it. Unknown elements
// (extensions such as nor:normalX, las:*) are accepted and ignored.
// Errors are kBadInput "name: XML byte B: /data3D/0/points: ..." (B: offset in the XML section).
// Thread-safety: pure function; value types.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

enum class E57FieldType { kInteger, kScaledInteger, kFloat, kDouble, kString };

// One terminal element of a compressed vector's prototype: one bytestream of each data packet.
struct E57Field {
  std::string name;  // path below the prototype: "cartesianX", "nor:normalX", "a/b"
  E57FieldType type = E57FieldType::kDouble;
  std::int64_t minimum = 0, maximum = 0;  // Integer / ScaledInteger raw limits
  double scale = 1, offset = 0;           // ScaledInteger: value = raw * scale + offset
  unsigned bits = 0;  // bits per record in the bytestream (0: a constant integer, no bytes)
  // Float limits when the prototype gives them (minimum / maximum attributes).
  std::optional<double> float_minimum, float_maximum;
};

struct E57Limits {
  double minimum = 0, maximum = 0;
};

struct E57IndexBounds {
  std::int64_t row_minimum = 0, row_maximum = 0, column_minimum = 0, column_maximum = 0;
};

struct E57Scan {
  std::uint32_t index = 0;  // position in data3D
  std::string guid, name, description;
  // Pose: world = R(rotation) · local + translation. Absent pose = identity.
  std::array<double, 4> rotation{1, 0, 0, 0};  // w x y z, unit length
  std::array<double, 3> translation{0, 0, 0};
  std::uint64_t points_offset = 0;  // physical offset of the compressed vector section
  std::uint64_t record_count = 0;
  std::vector<E57Field> prototype;  // in bytestream order
  std::optional<E57IndexBounds> index_bounds;
  std::optional<E57Limits> intensity_limits;
  std::optional<std::array<E57Limits, 3>> colour_limits;  // red, green, blue
  std::optional<std::array<double, 6>> cartesian_bounds;  // xmin xmax ymin ymax zmin zmax
  std::uint64_t xml_offset = 0;                           // of the data3D entry, for messages

  // Index of the prototype field called `name`, or -1.
  int FieldIndex(std::string_view field) const;
  // Row-major 4 × 4 world ← scan matrix of the pose.
  std::array<double, 16> PoseMatrix() const;
};

struct E57Image {
  std::string guid, name, associated_scan_guid;
  std::string representation;  // "pinhole", "spherical", "cylindrical", "visualReference"
  std::string encoding;        // "jpeg" or "png"
  std::uint64_t width = 0, height = 0;
  std::uint64_t blob_offset = 0, blob_bytes = 0;  // physical offset of its blob section, length
  bool has_mask = false;
  std::vector<double> pose;  // rotation w x y z (unit), translation x y z; empty: none given
  std::vector<std::pair<std::string, double>> parameters;  // the representation's other numbers
};

struct E57Document {
  std::string guid;
  std::int64_t version_major = 0, version_minor = 0;
  std::vector<E57Scan> scans;
  std::vector<E57Image> images;
};

// Parses the XML section `xml` of the file `name`.
Result<E57Document> ParseE57Xml(std::string_view xml, const std::string& name);

}  // namespace asbuilt
