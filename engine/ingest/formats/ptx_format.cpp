#include "engine/ingest/formats/ptx_format.hpp"

#include <fast_float/fast_float.h>

#include <cmath>
#include <cstdint>

#include "engine/ingest/sources/text_numbers.hpp"

namespace asbuilt {
namespace {

bool IsSpace(char c) {
  return c == ' ' || c == '\t' || c == '\r' || c == ',';
}

// Powers of ten exactly representable as doubles.
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

// The plain decimals scanners write ("-12.34567", at most 15 digits, no exponent) without the
// general parser: the digits as an integer below 2^53 divided by an exact power of ten is one
// correctly rounded operation, so the value is bit for bit what fast_float returns (Clinger's
// fast path). False, with `p` unchanged, for anything else; the caller then uses fast_float.
bool ParsePlainDecimal(const char*& p, const char* end, double& value) {
  const char* q = p;
  const bool negative = q < end && *q == '-';
  if (negative) ++q;
  std::uint64_t mantissa = 0;
  int digits = 0, fraction = 0;
  while (q < end && static_cast<unsigned char>(*q - '0') < 10) {
    mantissa = mantissa * 10 + static_cast<unsigned>(*q - '0');
    ++digits;
    ++q;
  }
  if (q < end && *q == '.') {
    ++q;
    while (q < end && static_cast<unsigned char>(*q - '0') < 10) {
      mantissa = mantissa * 10 + static_cast<unsigned>(*q - '0');
      ++digits;
      ++fraction;
      ++q;
    }
  }
  if (digits == 0 || digits > 15 || (q < end && !IsSpace(*q))) return false;
  const double magnitude = static_cast<double>(mantissa) / kPow10[fraction];
  value = negative ? -magnitude : magnitude;
  p = q;
  return true;
}

// Splits `line` into at most `max` numbers; returns the count, or -1 on a non-number (its text
// in `bad`), or -2 when there are more than `max` tokens.
int ParseNumbers(std::string_view line, double* values, int max, std::string_view& bad) {
  const char* p = line.data();
  const char* end = p + line.size();
  int count = 0;
  while (true) {
    while (p < end && IsSpace(*p))
      ++p;
    if (p == end) return count;
    if (count == max) return -2;
    const char* token = p;
    if (*p == '+') ++p;  // fast_float rejects a leading '+', C's strtod accepts it
    if (ParsePlainDecimal(p, end, values[count])) {
      ++count;
      continue;
    }
    const auto parsed = fast_float::from_chars(p, end, values[count]);
    if (parsed.ec != std::errc() || (parsed.ptr < end && !IsSpace(*parsed.ptr))) {
      const char* stop = token;
      while (stop < end && !IsSpace(*stop))
        ++stop;
      bad = std::string_view(token, static_cast<std::size_t>(stop - token));
      return -1;
    }
    p = parsed.ptr;
    ++count;
  }
}

Status ReadNumbersLine(TextSource& source, int expected, double* values, const char* what) {
  std::string_view line;
  Status status;
  const std::uint64_t number = source.line_number();
  if (!source.NextLine(line, &status)) {
    ASBUILT_RETURN_IF_ERROR(status);
    return LineError(source.path(), number,
                     std::string("file ends inside a PTX header (expected ") + what + ")");
  }
  std::string_view bad;
  const int count = ParseNumbers(line, values, expected, bad);
  if (count == -1)
    return LineError(source.path(), number, ShownText(bad) + " is not a number in the " + what);
  if (count != expected)
    return LineError(
        source.path(), number,
        std::string("PTX header ") + what + " needs " + std::to_string(expected) + " numbers");
  for (int i = 0; i < expected; ++i)
    if (!std::isfinite(values[i]))
      return LineError(source.path(), number, std::string("non-finite number in the ") + what);
  return Status::Ok();
}

}  // namespace

Status ReadPtxHeader(TextSource& source, PtxHeader& header) {
  header = PtxHeader{};
  header.line = source.line_number();
  double dims[2];
  ASBUILT_RETURN_IF_ERROR(ReadNumbersLine(source, 1, &dims[0], "column count"));
  ASBUILT_RETURN_IF_ERROR(ReadNumbersLine(source, 1, &dims[1], "row count"));
  for (int i = 0; i < 2; ++i)
    if (dims[i] < 1 || dims[i] > 1e7 || dims[i] != std::floor(dims[i]))
      return LineError(
          source.path(), header.line + i,
          std::string(i == 0 ? "column" : "row") + " count must be a positive integer");
  header.columns = static_cast<std::uint32_t>(dims[0]);
  header.rows = static_cast<std::uint32_t>(dims[1]);
  if (std::uint64_t{header.columns} * header.rows > (1ull << 31))
    return LineError(source.path(), header.line,
                     "grid of " + std::to_string(header.columns) + " x " +
                         std::to_string(header.rows) + " cells is too large");
  ASBUILT_RETURN_IF_ERROR(ReadNumbersLine(source, 3, header.position.data(), "scanner position"));
  for (int axis = 0; axis < 3; ++axis)
    ASBUILT_RETURN_IF_ERROR(
        ReadNumbersLine(source, 3, header.axes.data() + 3 * axis, "scanner axis"));
  double printed[16];
  for (int row = 0; row < 4; ++row)
    ASBUILT_RETURN_IF_ERROR(ReadNumbersLine(source, 4, printed + 4 * row, "transformation matrix"));
  // PTX prints the transpose: its last row is the translation.
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      header.pose[4 * i + j] = printed[4 * j + i];
  return Status::Ok();
}

Status ParsePtxPoints(std::string_view text, std::uint64_t first_line, const std::string& path,
                      PointBatch& points, std::size_t lines) {
  points.Clear();
  const std::size_t estimate = lines > 0 ? lines : text.size() / 24 + 1;
  points.xyz.reserve(3 * estimate);
  points.intensity.reserve(estimate);
  points.rgb.reserve(3 * estimate);
  points.valid.reserve(estimate);
  return ForEachLine(text, first_line, [&](std::string_view line, std::uint64_t line_number) {
    double v[7];
    std::string_view bad;
    const int count = ParseNumbers(line, v, 7, bad);
    if (count == -1) return LineError(path, line_number, ShownText(bad) + " is not a number");
    if (count == -2 || count == 5 || count < 3)
      return LineError(path, line_number,
                       "a PTX point line has 3, 4, 6 or 7 numbers, this one " +
                           (count == -2 ? std::string("more than 7") : std::to_string(count)));
    for (int i = 0; i < count; ++i)
      if (!std::isfinite(v[i]))
        return LineError(path, line_number, "non-finite number (NaN or Inf)");
    const bool has_intensity = count == 4 || count == 7;
    const bool has_colour = count >= 6;
    const int colour_at = has_intensity ? 4 : 3;
    const bool returned = v[0] != 0.0 || v[1] != 0.0 || v[2] != 0.0;
    points.xyz.insert(points.xyz.end(), {v[0], v[1], v[2]});
    points.intensity.push_back(has_intensity ? static_cast<float>(v[3]) : 0.5f);
    if (has_colour) {
      for (int c = 0; c < 3; ++c) {
        const double value = v[colour_at + c];
        if (value < 0 || value > 255 || value != std::floor(value))
          return LineError(
              path, line_number,
              "colour component " + std::to_string(value) + " is not an integer 0..255");
        points.rgb.push_back(static_cast<std::uint8_t>(value));
      }
      ++points.with_colour;
    } else {
      points.rgb.insert(points.rgb.end(), {0, 0, 0});
    }
    points.valid.push_back(returned ? 1 : 0);
    return Status::Ok();
  });
}

}  // namespace asbuilt
