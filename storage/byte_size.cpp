#include "storage/byte_size.hpp"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>

namespace asbuilt {

Result<std::uint64_t> ParseByteSize(std::string_view text) {
  const std::string quoted = "'" + std::string(text) + "'";
  std::size_t pos = 0;
  while (pos < text.size() &&
         (std::isdigit(static_cast<unsigned char>(text[pos])) || text[pos] == '.'))
    ++pos;
  if (pos == 0) return Status::InvalidArgument("size " + quoted + " does not start with a number");
  double number = 0;
  const auto parsed = std::from_chars(text.data(), text.data() + pos, number);
  if (parsed.ec != std::errc() || parsed.ptr != text.data() + pos)
    return Status::InvalidArgument("size " + quoted + " has a malformed number");

  std::string unit;
  for (char c : text.substr(pos))
    if (c != ' ') unit += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  double scale = 1;
  if (!unit.empty() && unit != "B") {
    const std::string_view suffix = std::string_view(unit).substr(1);
    const std::size_t exponent = std::string_view("KMGT").find(unit[0]);
    if (exponent == std::string_view::npos || !(suffix.empty() || suffix == "B" || suffix == "IB"))
      return Status::InvalidArgument("size " + quoted +
                                     " has an unknown unit (use B, K, M, G or T)");
    scale = std::ldexp(1.0, 10 * static_cast<int>(exponent + 1));
  }
  const double bytes = std::round(number * scale);
  if (!(bytes <= 4.611686018427388e18))  // 2^62, also rejects NaN
    return Status::InvalidArgument("size " + quoted + " is too large");
  return static_cast<std::uint64_t>(bytes);
}

std::string FormatByteSize(std::uint64_t bytes) {
  static constexpr const char* kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB"};
  double value = static_cast<double>(bytes);
  int unit = 0;
  while (value >= 1024.0 && unit < 5) {
    value /= 1024.0;
    ++unit;
  }
  char buffer[32];
  if (unit == 0)
    std::snprintf(buffer, sizeof buffer, "%llu B", static_cast<unsigned long long>(bytes));
  else
    std::snprintf(buffer, sizeof buffer,
                  value < 10    ? "%.2f %s"
                  : value < 100 ? "%.1f %s"
                                : "%.0f %s",
                  value, kUnits[unit]);
  return buffer;
}

}  // namespace asbuilt
