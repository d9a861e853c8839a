#include "tools/simulator/ptx_format.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>

namespace asbuilt::sim {
namespace {

constexpr std::int64_t kPowers[10] = {1,      10,      100,      1000,      10000,
                                      100000, 1000000, 10000000, 100000000, 1000000000};

}  // namespace

char* AppendFixed(char* out, double value, int decimals) {
  if (!(std::abs(value) < 1e9)) {
    // Out of the fixed-point range (or not finite): exact shortest form, still a valid number
    // for strtod. 26 bytes hold any double's shortest representation.
    return std::to_chars(out, out + 26, value).ptr;
  }
  const std::int64_t scale = kPowers[decimals];
  // |value|·10^9 < 1e18 < 2^63: no overflow for any decimals ≤ 9.
  std::int64_t scaled = std::llround(value * static_cast<double>(scale));
  if (scaled < 0) {
    *out++ = '-';
    scaled = -scaled;
  }
  const std::int64_t whole = scaled / scale;
  std::int64_t fraction = scaled % scale;
  out = std::to_chars(out, out + 20, whole).ptr;
  if (decimals > 0) {
    *out++ = '.';
    for (int k = decimals - 1; k >= 0; --k) {
      out[k] = static_cast<char>('0' + fraction % 10);
      fraction /= 10;
    }
    out += decimals;
  }
  return out;
}

char* AppendPointLine(char* out, double x, double y, double z, double intensity) {
  out = AppendFixed(out, x, kPtxCoordinateDecimals);
  *out++ = ' ';
  out = AppendFixed(out, y, kPtxCoordinateDecimals);
  *out++ = ' ';
  out = AppendFixed(out, z, kPtxCoordinateDecimals);
  *out++ = ' ';
  out = AppendFixed(out, intensity, kPtxIntensityDecimals);
  *out++ = '\n';
  return out;
}

std::string PtxHeader(const Station& station) {
  char buffer[1024];
  char* p = buffer;
  auto number = [&](double v) { p = AppendFixed(p, v, 9); };
  auto row3 = [&](const Vec3& v, const char* tail) {
    number(v.x());
    *p++ = ' ';
    number(v.y());
    *p++ = ' ';
    number(v.z());
    for (const char* t = tail; *t != 0; ++t)
      *p++ = *t;
    *p++ = '\n';
  };
  p = std::to_chars(p, p + 16, station.scanner.columns).ptr;
  *p++ = '\n';
  p = std::to_chars(p, p + 16, station.scanner.rows).ptr;
  *p++ = '\n';
  const Mat3& r = station.rotation;
  row3(station.position, "");
  for (int k = 0; k < 3; ++k)
    row3(r.col(k), "");
  for (int k = 0; k < 3; ++k)
    row3(r.col(k), " 0");
  row3(station.position, " 1");
  return std::string(buffer, p);
}

}  // namespace asbuilt::sim
