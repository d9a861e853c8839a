#include "engine/ingest/formats/xyz_format.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "engine/ingest/formats/record_chunker.hpp"
#include "engine/ingest/sources/text_numbers.hpp"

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
  XyzReader(RecordChunker chunker, std::string name, char delimiter, Columns columns)
      : chunker_(std::move(chunker)),
        name_(std::move(name)),
        delimiter_(delimiter),
        columns_(columns) {
    header_.has_intensity = columns.intensity >= 0;
    header_.intensity_is_float = true;
    header_.has_colour = columns.r >= 0;
  }

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) override {
    return chunker_.Next(chunk, max_bytes);
  }

  Status ParseChunk(const RawChunk& chunk, PointBatch& out) const override {
    out.Clear();
    const std::size_t estimate = chunk.bytes.size() / 24 + 1;
    out.xyz.reserve(3 * estimate);
    out.intensity.reserve(estimate);
    out.valid.reserve(estimate);
    std::vector<std::string_view> fields;
    const int wanted[7] = {columns_.x, columns_.y, columns_.z, columns_.intensity,
                           columns_.r, columns_.g, columns_.b};
    return ForEachLine(
        chunk.bytes, chunk.first_line, [&](std::string_view line, std::uint64_t line_number) {
          if (IsBlankOrComment(line)) return Status::Ok();
          SplitFields(line, delimiter_, fields);
          if (static_cast<int>(fields.size()) != columns_.count)
            return LineError(name_, line_number,
                             "has " + std::to_string(fields.size()) + " fields, the first line " +
                                 std::to_string(columns_.count));
          double v[7] = {};
          std::string problem;
          if (!ParseFiniteFields(fields, wanted, 7, v, problem))
            return LineError(name_, line_number, problem);
          out.xyz.insert(out.xyz.end(), {v[0], v[1], v[2]});
          out.intensity.push_back(columns_.intensity >= 0 ? static_cast<float>(v[3]) : 0.5f);
          if (columns_.r >= 0) {
            for (int c = 4; c < 7; ++c) {
              if (v[c] < 0 || v[c] > 255 || v[c] != std::floor(v[c]))
                return LineError(
                    name_, line_number,
                    "colour component " + std::to_string(v[c]) + " is not an integer 0..255");
              out.rgb.push_back(static_cast<std::uint8_t>(v[c]));
            }
          }
          out.valid.push_back(1);
          return Status::Ok();
        });
  }

  Status Rewind() override { return chunker_.Rewind(); }
  std::uint64_t data_bytes() const override { return chunker_.data_bytes(); }
  std::uint64_t data_offset() const override { return chunker_.data_offset(); }

 private:
  RecordChunker chunker_;  // used by the serial stage only
  std::string name_;
  char delimiter_;
  Columns columns_;
};

// The columns of a first line of numbers: x y z [intensity] [r g b].
bool NumericColumns(int n, Columns& columns) {
  if (n != 3 && n != 4 && n != 6 && n != 7) return false;
  columns.x = 0;
  columns.y = 1;
  columns.z = 2;
  if (n == 4 || n == 7) columns.intensity = 3;
  if (n >= 6) {
    columns.r = n - 3;
    columns.g = n - 2;
    columns.b = n - 1;
  }
  return true;
}

// The columns a line of names names (the first of each that repeats).
void NamedColumns(const std::vector<std::string_view>& fields, Columns& columns) {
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
}

}  // namespace

Result<std::unique_ptr<PointReader>> OpenXyzReader(const std::string& path,
                                                   const std::string& name) {
  ASBUILT_ASSIGN_OR_RETURN(TextSource source, TextSource::Open(path));
  std::string_view line;
  Status status;
  std::uint64_t data_offset = 0, data_line = 0;  // the first line that is not blank or a comment
  while (true) {
    data_offset = source.offset();
    data_line = source.line_number();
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
  if (numeric && !NumericColumns(columns.count, columns))
    return LineError(name, data_line,
                     "an XYZ line has 3, 4, 6 or 7 numbers (x y z [intensity] [r g b]), this one " +
                         std::to_string(columns.count));
  if (!numeric) {
    NamedColumns(fields, columns);
    if (columns.x < 0 || columns.y < 0 || columns.z < 0)
      return LineError(
          name, data_line,
          "the header line names no x, y and z columns (it has " + ShownText(line) + ")");
    if ((columns.r >= 0) != (columns.g >= 0) || (columns.r >= 0) != (columns.b >= 0))
      return LineError(name, data_line, "the header line names some but not all of r, g, b");
    data_offset = source.offset();  // the data start after the names
    data_line = source.line_number();
  }
  RecordChunker::Body body;
  body.name = name;
  body.offset = data_offset;
  body.lines = data_line - 1;
  body.count = RecordChunker::kToEnd;
  ASBUILT_ASSIGN_OR_RETURN(RecordChunker chunker,
                           RecordChunker::OfText(std::move(source), std::move(body)));
  return std::unique_ptr<PointReader>(
      std::make_unique<XyzReader>(std::move(chunker), name, delimiter, columns));
}

}  // namespace asbuilt
