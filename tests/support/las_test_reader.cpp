#include "tests/support/las_test_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace asbuilt::testing {
namespace {

template <typename T>
T At(const std::string& bytes, std::size_t offset) {
  if (offset + sizeof(T) > bytes.size()) throw std::runtime_error("read past the end of the file");
  T v;
  std::memcpy(&v, bytes.data() + offset, sizeof v);
  return v;
}

void Require(bool ok, const std::string& rule) {
  if (!ok) throw std::runtime_error("LAS rule broken: " + rule);
}

std::string Text(const std::string& bytes, std::size_t offset, std::size_t size) {
  std::string t = bytes.substr(offset, size);
  return t.substr(0, t.find('\0'));
}

// §2.6.6-2.6.10: the base record lengths of formats 6-10; colour at byte 30 in 7, 8 and 10.
constexpr std::uint16_t kBaseLength[11] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};

LasTestPoint Record(const std::string& b, std::size_t at, const LasTestFile& f) {
  LasTestPoint p;
  for (int k = 0; k < 3; ++k)
    p.raw[k] = At<std::int32_t>(b, at + 4 * static_cast<std::size_t>(k));
  p.x = p.raw[0] * f.scale[0] + f.offset[0];
  p.y = p.raw[1] * f.scale[1] + f.offset[1];
  p.z = p.raw[2] * f.scale[2] + f.offset[2];
  p.intensity = At<std::uint16_t>(b, at + 12);
  const auto returns = At<std::uint8_t>(b, at + 14);
  p.return_number = returns & 0x0F;
  p.number_of_returns = returns >> 4;
  p.classification = At<std::uint8_t>(b, at + 16);
  p.flags_byte = At<std::uint8_t>(b, at + 15);
  p.user_data = At<std::uint8_t>(b, at + 17);
  p.scan_angle = At<std::int16_t>(b, at + 18);
  p.point_source_id = At<std::uint16_t>(b, at + 20);
  p.gps_time = At<double>(b, at + 22);
  if (f.format == 7 || f.format == 8 || f.format == 10)
    for (int k = 0; k < 3; ++k)
      p.rgb[static_cast<std::size_t>(k)] = At<std::uint16_t>(b, at + 30 + 2 * k);
  return p;
}

void ReadHeader(const std::string& b, LasTestFile& f) {
  Require(b.compare(0, 4, "LASF") == 0, "File Signature is \"LASF\" (§2.4)");
  f.global_encoding = At<std::uint16_t>(b, 6);
  f.major = At<std::uint8_t>(b, 24);
  f.minor = At<std::uint8_t>(b, 25);
  f.system = Text(b, 26, 32);
  f.software = Text(b, 58, 32);
  f.header_size = At<std::uint16_t>(b, 94);
  f.data_offset = At<std::uint32_t>(b, 96);
  f.vlr_count = At<std::uint32_t>(b, 100);
  f.format = At<std::uint8_t>(b, 104);
  f.record_length = At<std::uint16_t>(b, 105);
  f.legacy_count = At<std::uint32_t>(b, 107);
  for (std::size_t i = 0; i < 5; ++i)
    f.legacy_by_return[i] = At<std::uint32_t>(b, 111 + 4 * i);
  for (std::size_t k = 0; k < 3; ++k) {
    f.scale[k] = At<double>(b, 131 + 8 * k);
    f.offset[k] = At<double>(b, 155 + 8 * k);
    f.max[k] = At<double>(b, 179 + 16 * k);
    f.min[k] = At<double>(b, 187 + 16 * k);
  }
  f.count = At<std::uint64_t>(b, 247);
  for (std::size_t i = 0; i < 15; ++i)
    f.by_return[i] = At<std::uint64_t>(b, 255 + 8 * i);
  Require(f.major == 1 && f.minor == 4, "version 1.4");
  Require(f.header_size >= 375, "Header Size of 1.4 is at least 375 bytes");
  Require(f.data_offset >= f.header_size, "Offset to Point Data is past the header");
  Require(f.format <= 10 && f.record_length >= kBaseLength[f.format],
          "Point Data Record Length holds the format's fields");
  Require(At<std::uint64_t>(b, 235) == 0 && At<std::uint32_t>(b, 243) == 0, "no EVLRs");
  if (f.format >= 6) {
    Require(f.legacy_count == 0, "legacy point count is zero for formats 6-10 (§2.4)");
    for (std::uint32_t v : f.legacy_by_return)
      Require(v == 0, "legacy points by return are zero for formats 6-10 (§2.4)");
    Require((f.global_encoding & 16) != 0, "the WKT bit is set for formats 6-10 (§2.4)");
  }
}

}  // namespace

LasTestFile ReadLasForTest(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  const std::string b{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  LasTestFile f;
  ReadHeader(b, f);
  Require(b.size() == f.data_offset + f.count * f.record_length,
          "the file is the data offset plus count × record length bytes");
  std::uint64_t sum = 0;
  for (std::uint64_t v : f.by_return)
    sum += v;
  Require(sum == f.count, "points by return sum to the point count");
  std::array<std::uint64_t, 15> by_return{};
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::uint64_t i = 0; i < f.count; ++i) {
    const LasTestPoint p = Record(b, f.data_offset + i * f.record_length, f);
    Require(p.return_number >= 1 && p.return_number <= p.number_of_returns,
            "1 <= return number <= number of returns");
    ++by_return[p.return_number - 1];
    const double v[3] = {p.x, p.y, p.z};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], v[k]);
      hi[k] = std::max(hi[k], v[k]);
    }
    f.points.push_back(p);
  }
  Require(by_return == f.by_return, "points by return count the records' return numbers");
  for (std::size_t k = 0; f.count > 0 && k < 3; ++k)
    Require(std::abs(lo[k] - f.min[k]) <= 1e-9 * std::max(1.0, std::abs(lo[k])) &&
                std::abs(hi[k] - f.max[k]) <= 1e-9 * std::max(1.0, std::abs(hi[k])),
            "Min/Max X Y Z are the records' extents");
  return f;
}

}  // namespace asbuilt::testing
