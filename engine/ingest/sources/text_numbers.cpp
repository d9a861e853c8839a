#include "engine/ingest/sources/text_numbers.hpp"

#include <fast_float/fast_float.h>

#include <algorithm>
#include <cmath>

namespace asbuilt {
namespace {

bool IsBlank(char c) {
  return c == ' ' || c == '\t' || c == '\r';
}

}  // namespace

void SplitFields(std::string_view line, char delimiter, std::vector<std::string_view>& fields) {
  fields.clear();
  while (!line.empty() && IsBlank(line.back()))
    line.remove_suffix(1);
  const char* p = line.data();
  const char* end = p + line.size();
  if (delimiter == 0) {
    while (true) {
      while (p < end && IsBlank(*p))
        ++p;
      if (p == end) return;
      const char* start = p;
      while (p < end && !IsBlank(*p))
        ++p;
      fields.emplace_back(start, static_cast<std::size_t>(p - start));
    }
  }
  if (line.empty()) return;
  while (true) {
    const char* start = p;
    while (p < end && *p != delimiter)
      ++p;
    const char* stop = p;
    while (start < stop && IsBlank(*start))
      ++start;
    while (stop > start && IsBlank(stop[-1]))
      --stop;
    fields.emplace_back(start, static_cast<std::size_t>(stop - start));
    if (p == end) return;
    ++p;  // past the delimiter
  }
}

bool ParseNumber(std::string_view token, double& value) {
  const char* p = token.data();
  const char* end = p + token.size();
  if (p < end && *p == '+') ++p;  // fast_float rejects a leading '+', strtod accepts it
  if (p == end) return false;
  const auto parsed = fast_float::from_chars(p, end, value);
  return parsed.ec == std::errc() && parsed.ptr == end;
}

bool IsBlankOrComment(std::string_view line) {
  std::size_t i = 0;
  while (i < line.size() && IsBlank(line[i]))
    ++i;
  if (i == line.size() || line[i] == '#') return true;
  return line.substr(i).starts_with("//");
}

bool ParseFiniteFields(const std::vector<std::string_view>& fields, const int* wanted, int count,
                       double* values, std::string& problem) {
  for (int k = 0; k < count; ++k) {
    if (wanted[k] < 0) continue;
    const std::string_view field = fields[static_cast<std::size_t>(wanted[k])];
    if (!ParseNumber(field, values[k])) {
      problem = ShownText(field) + " is not a number";
      return false;
    }
    if (!std::isfinite(values[k])) {
      problem = "non-finite number (NaN or Inf)";
      return false;
    }
  }
  return true;
}

std::string ShownText(std::string_view text, std::size_t max_bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out = "'";
  const std::size_t shown = std::min(text.size(), max_bytes);
  for (std::size_t i = 0; i < shown; ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += static_cast<char>(c);
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    }
  }
  out += shown < text.size() ? "'..." : "'";
  return out;
}

Status LineError(const std::string& name, std::uint64_t line, const std::string& problem) {
  return Status::BadInput(name + ": line " + std::to_string(line) + ": " + problem);
}

}  // namespace asbuilt
