// An independent LAS 1.4 reader for tests: it reads a file by the field offsets and record
// layouts of the ASPRS LAS Specification 1.4 R15 (§2.4 public header block, §2.6 point data
// records 6-10) without the repo's ingest reader, and checks the rules a writer must keep:
// signature, version, header size, data offset, file length = data offset + count × record
// length, the legacy counts zero for formats 6 and over, points by return summing to the count,
// return numbers within 1..15, and bounds equal to the records' extents.
// Thread-safety: a function; reentrant.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace asbuilt::testing {

struct LasTestPoint {
  double x = 0, y = 0, z = 0;
  std::int32_t raw[3] = {0, 0, 0};
  std::uint16_t intensity = 0;
  unsigned return_number = 0, number_of_returns = 0, classification = 0;
  std::uint8_t flags_byte = 0;  // byte 15: classification flags, scanner channel, scan flags
  std::uint8_t user_data = 0;
  std::int16_t scan_angle = 0;
  std::uint16_t point_source_id = 0;
  std::array<std::uint16_t, 3> rgb{0, 0, 0};  // formats 7, 8, 10
  double gps_time = 0;
};

struct LasTestFile {
  unsigned major = 0, minor = 0, format = 0;
  std::uint16_t global_encoding = 0, header_size = 0, record_length = 0;
  std::uint32_t data_offset = 0, vlr_count = 0, legacy_count = 0;
  std::array<std::uint32_t, 5> legacy_by_return{};
  std::array<double, 3> scale{}, offset{}, min{}, max{};
  std::uint64_t count = 0;
  std::array<std::uint64_t, 15> by_return{};
  std::string system, software;
  std::vector<LasTestPoint> points;
};

// The file at `path`; throws std::runtime_error naming the rule it breaks.
LasTestFile ReadLasForTest(const std::string& path);

}  // namespace asbuilt::testing
