#include "engine/ingest/xyz_format.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "engine/ingest/text_numbers.hpp"
#include "engine/ingest/text_source.hpp"

namespace asbuilt {
namespace {

struct Columns {
  int count = 0;  // fields per line
  int x = -1, y = -1, z = -1, intensity = -1, r = -1, g = -1, b = -1;
};

std::string Lower(std::string_view name) {
  std::string out;
  for (char c : name)
    if (c != '"' && c != '\'')
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

class XyzReader final : public PointReader {
 public:
  XyzReader(TextSource source, std::string name, char delimiter, Columns columns,
            std::uint64_t data_offset, std::uint64_t data_line)
      : source_(std::move(source)),
        name_(std::move(name)),
        delimiter_(delimiter),
        columns_(columns),
        data_offset_(data_offset),
        data_line_(data_line) {
    header_.has_intensity = columns.intensity >= 0;
    header_.intensity_is_float = true;
    header_.has_colour = columns.r >= 0;
  }

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) override {
    chunk.first_line = source_.line_number();
    chunk.first_offset = source_.offset();
    ASBUILT_ASSIGN_OR_RETURN(chunk.count, source_.TakeLines(~0ull, max_bytes, chunk.bytes));
    chunk.end_offset = source_.offset();
    return chunk.count > 0;
  }

  Status ParseChunk(const RawChunk& chunk, PointBatch& out) const override {
    out.Clear();
    const std::size_t estimate = chunk.bytes.size() / 24 + 1;
    out.xyz.reserve(3 * estimate);
    out.intensity.reserve(estimate);
    out.valid.reserve(estimate);
    std::vector<std::string_view> fields;
    std::string_view text = chunk.bytes;
    std::uint64_t line_number = chunk.first_line;
    for (std::size_t pos = 0; pos < text.size(); ++line_number) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      const std::string_view line = text.substr(pos, end - pos);
      pos = end + 1;
      if (IsBlankOrComment(line)) continue;
      SplitFields(line, delimiter_, fields);
      auto error = [&](const std::string& problem) {
        return Status::BadInput(name_ + ": line " + std::to_string(line_number) + ": " + problem);
      };
      if (static_cast<int>(fields.size()) != columns_.count)
        return error("has " + std::to_string(fields.size()) + " fields, the first line " +
                     std::to_string(columns_.count));
      double v[7] = {};
      const int wanted[7] = {columns_.x, columns_.y, columns_.z, columns_.intensity,
                             columns_.r, columns_.g, columns_.b};
      for (int k = 0; k < 7; ++k) {
        if (wanted[k] < 0) continue;
        const std::string_view field = fields[static_cast<std::size_t>(wanted[k])];
        if (!ParseNumber(field, v[k])) return error("'" + std::string(field) + "' is not a number");
        if (!std::isfinite(v[k])) return error("non-finite number (NaN or Inf)");
      }
      out.xyz.insert(out.xyz.end(), {v[0], v[1], v[2]});
      out.intensity.push_back(columns_.intensity >= 0 ? static_cast<float>(v[3]) : 0.5f);
      if (columns_.r >= 0) {
        for (int c = 4; c < 7; ++c) {
          if (v[c] < 0 || v[c] > 255 || v[c] != std::floor(v[c]))
            return error("colour component " + std::to_string(v[c]) + " is not an integer 0..255");
          out.rgb.push_back(static_cast<std::uint8_t>(v[c]));
        }
      }
      out.valid.push_back(1);
    }
    return Status::Ok();
  }

  Status Rewind() override { return source_.Seek(data_offset_, data_line_ - 1); }
  std::uint64_t data_bytes() const override { return source_.size_bytes() - data_offset_; }

 private:
  TextSource source_;  // used by the serial stage only
  std::string name_;
  char delimiter_;
  Columns columns_;
  std::uint64_t data_offset_, data_line_;
};

}  // namespace

Result<std::unique_ptr<PointReader>> OpenXyzReader(const std::string& path,
                                                   const std::string& name) {
  ASBUILT_ASSIGN_OR_RETURN(TextSource source, TextSource::Open(path));
  std::string_view line;
  Status status;
  std::uint64_t offset = 0, number = 0;
  while (true) {
    offset = source.offset();
    number = source.line_number();
    if (!source.NextLine(line, &status)) {
      ASBUILT_RETURN_IF_ERROR(status);
      return Status::BadInput(name + ": holds no points");
    }
    if (!IsBlankOrComment(line)) break;
  }
  const char delimiter = line.find(',') != std::string_view::npos   ? ','
                         : line.find(';') != std::string_view::npos ? ';'
                                                                    : '\0';
  std::vector<std::string_view> fields;
  SplitFields(line, delimiter, fields);
  Columns columns;
  columns.count = static_cast<int>(fields.size());
  const bool numeric = std::all_of(fields.begin(), fields.end(), [](std::string_view f) {
    double value;
    return ParseNumber(f, value);
  });
  auto error = [&](const std::string& problem) {
    return Status::BadInput(name + ": line " + std::to_string(number) + ": " + problem);
  };
  std::uint64_t data_offset = offset, data_line = number;
  if (numeric) {
    const int n = columns.count;
    if (n != 3 && n != 4 && n != 6 && n != 7)
      return error("an XYZ line has 3, 4, 6 or 7 numbers (x y z [intensity] [r g b]), this one " +
                   std::to_string(n));
    columns.x = 0;
    columns.y = 1;
    columns.z = 2;
    if (n == 4 || n == 7) columns.intensity = 3;
    if (n >= 6) {
      columns.r = n - 3;
      columns.g = n - 2;
      columns.b = n - 1;
    }
  } else {
    for (int i = 0; i < columns.count; ++i) {
      const std::string key = Lower(fields[static_cast<std::size_t>(i)]);
      int* slot =
          key == "x"   ? &columns.x
          : key == "y" ? &columns.y
          : key == "z" ? &columns.z
          : (key == "intensity" || key == "i" || key == "scalar_intensity" || key == "reflectance")
              ? &columns.intensity
          : (key == "r" || key == "red")   ? &columns.r
          : (key == "g" || key == "green") ? &columns.g
          : (key == "b" || key == "blue")  ? &columns.b
                                           : nullptr;
      if (slot && *slot < 0) *slot = i;
    }
    if (columns.x < 0 || columns.y < 0 || columns.z < 0)
      return error("the header line names no x, y and z columns (it has '" + std::string(line) +
                   "')");
    if ((columns.r >= 0) != (columns.g >= 0) || (columns.r >= 0) != (columns.b >= 0))
      return error("the header line names some but not all of r, g, b");
    data_offset = source.offset();
    data_line = source.line_number();
  }
  auto reader = std::make_unique<XyzReader>(std::move(source), name, delimiter, columns,
                                            data_offset, data_line);
  ASBUILT_RETURN_IF_ERROR(reader->Rewind());
  return std::unique_ptr<PointReader>(std::move(reader));
}

}  // namespace asbuilt
