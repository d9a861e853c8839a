#include "engine/ingest/formats/ply_format.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <optional>

#include "engine/ingest/formats/ply_range_grid.hpp"
#include "engine/ingest/formats/record_chunker.hpp"
#include "engine/ingest/sources/text_numbers.hpp"

namespace asbuilt {
namespace {

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };
enum class PlyEncoding { kAscii, kLittle, kBig };

bool ParseType(std::string_view name, PlyType& type) {
  static const std::pair<const char*, PlyType> kNames[] = {
      {"char", PlyType::kInt8},      {"int8", PlyType::kInt8},       {"uchar", PlyType::kUint8},
      {"uint8", PlyType::kUint8},    {"short", PlyType::kInt16},     {"int16", PlyType::kInt16},
      {"ushort", PlyType::kUint16},  {"uint16", PlyType::kUint16},   {"int", PlyType::kInt32},
      {"int32", PlyType::kInt32},    {"uint", PlyType::kUint32},     {"uint32", PlyType::kUint32},
      {"float", PlyType::kFloat32},  {"float32", PlyType::kFloat32}, {"double", PlyType::kFloat64},
      {"float64", PlyType::kFloat64}};
  for (const auto& [text, value] : kNames)
    if (name == text) {
      type = value;
      return true;
    }
  return false;
}

std::size_t SizeOf(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
    case PlyType::kUint8:
      return 1;
    case PlyType::kInt16:
    case PlyType::kUint16:
      return 2;
    case PlyType::kInt32:
    case PlyType::kUint32:
    case PlyType::kFloat32:
      return 4;
    case PlyType::kFloat64:
      return 8;
  }
  return 0;
}

bool IsFloat(PlyType type) {
  return type == PlyType::kFloat32 || type == PlyType::kFloat64;
}

// Largest value of an integer type: how integer intensities and colours are normalised.
double TypeMax(PlyType type) {
  switch (type) {
    case PlyType::kInt8:
      return 127;
    case PlyType::kUint8:
      return 255;
    case PlyType::kInt16:
      return 32767;
    case PlyType::kUint16:
      return 65535;
    case PlyType::kInt32:
      return 2147483647.0;
    case PlyType::kUint32:
      return 4294967295.0;
    default:
      return 1;
  }
}

template <typename T>
T Load(const std::uint8_t* p, bool swap) {
  std::uint8_t bytes[sizeof(T)];
  std::memcpy(bytes, p, sizeof(T));
  if (swap) std::reverse(bytes, bytes + sizeof(T));
  T value;
  std::memcpy(&value, bytes, sizeof(T));
  return value;
}

double LoadScalar(const std::uint8_t* p, PlyType type, bool swap) {
  switch (type) {
    case PlyType::kInt8:
      return Load<std::int8_t>(p, false);
    case PlyType::kUint8:
      return p[0];
    case PlyType::kInt16:
      return Load<std::int16_t>(p, swap);
    case PlyType::kUint16:
      return Load<std::uint16_t>(p, swap);
    case PlyType::kInt32:
      return Load<std::int32_t>(p, swap);
    case PlyType::kUint32:
      return Load<std::uint32_t>(p, swap);
    case PlyType::kFloat32:
      return Load<float>(p, swap);
    case PlyType::kFloat64:
      return Load<double>(p, swap);
  }
  return 0;
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  bool list = false;
  PlyType count_type = PlyType::kUint8;  // lists: type of the length, then `type` per item
  std::size_t offset = 0;                // fixed-size elements: byte offset in the record
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::uint64_t line = 0;  // header line declaring it
  std::vector<PlyProperty> properties;
  bool has_list = false;
  std::size_t fixed_size = 0;  // record size without lists (their lengths not counted)
};

// Which vertex properties the reader uses (indices into the vertex element's properties).
struct VertexLayout {
  int x = -1, y = -1, z = -1, intensity = -1, red = -1, green = -1, blue = -1;
};

std::uint8_t ColourOf(double value, PlyType type) {
  if (type == PlyType::kUint8) return static_cast<std::uint8_t>(std::clamp(value, 0.0, 255.0));
  const double unit = IsFloat(type) ? value : value / TypeMax(type);
  return static_cast<std::uint8_t>(std::lround(std::clamp(unit, 0.0, 1.0) * 255.0));
}

float IntensityOf(double value, PlyType type) {
  return static_cast<float>(IsFloat(type) ? value : value / TypeMax(type));
}

class PlyReader final : public PointReader {
 public:
  PlyReader(std::string path, std::string name, PlyEncoding encoding,
            std::vector<PlyElement> elements, std::size_t vertex_element, VertexLayout layout,
            std::uint64_t data_offset, std::uint64_t header_lines)
      : path_(std::move(path)),
        name_(std::move(name)),
        encoding_(encoding),
        elements_(std::move(elements)),
        vertex_element_(vertex_element),
        layout_(layout),
        data_offset_(data_offset),
        header_lines_(header_lines) {
    const PlyElement& vertex = elements_[vertex_element_];
    header_.points = vertex.count;
    header_.has_intensity = layout_.intensity >= 0;
    header_.intensity_is_float = header_.has_intensity && IsFloat(Property(layout_.intensity).type);
    header_.has_colour = layout_.red >= 0;
    DeclareAttributes();
  }

  Status OpenBody() {
    const PlyElement& vertex = elements_[vertex_element_];
    RecordChunker::Body body;
    body.name = name_;
    body.offset = data_offset_;
    body.lines = header_lines_;
    body.count = vertex.count;
    body.record_bytes = vertex.fixed_size;
    body.noun = "vertices";
    body.declared_by = "the header";
    body.what = "the vertex data";
    auto opened = encoding_ == PlyEncoding::kAscii
                      ? RecordChunker::OpenText(path_, std::move(body))
                      : RecordChunker::OpenBinary(path_, std::move(body));
    if (!opened.ok()) return opened.status();
    chunker_.emplace(std::move(opened).value());
    return Rewind();
  }

  Status Rewind() override {
    ASBUILT_RETURN_IF_ERROR(chunker_->Rewind());
    for (std::size_t e = 0; e < vertex_element_; ++e)
      ASBUILT_RETURN_IF_ERROR(SkipElement(elements_[e]));
    return Status::Ok();
  }

  std::uint64_t data_bytes() const override { return chunker_->data_bytes(); }
  std::uint64_t data_offset() const override { return chunker_->data_offset(); }

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) override {
    if (chunker_->left() == 0) {
      if (!tail_checked_) {
        for (std::size_t e = vertex_element_ + 1; e < elements_.size(); ++e)
          ASBUILT_RETURN_IF_ERROR(SkipElement(elements_[e]));
        ASBUILT_RETURN_IF_ERROR(CheckEnd());
        tail_checked_ = true;
      }
      return false;
    }
    return chunker_->Next(chunk, max_bytes);
  }

  Status ParseChunk(const RawChunk& chunk, PointBatch& out) const override {
    out.Clear();
    const auto n = static_cast<std::size_t>(chunk.count);
    out.xyz.reserve(3 * n);
    out.intensity.reserve(n);
    out.valid.assign(n, 1);
    if (header_.has_colour) out.rgb.reserve(3 * n);
    out.attributes.resize(header_.attributes.record_bytes() * n);
    ASBUILT_RETURN_IF_ERROR(chunker_->is_text() ? ParseAscii(chunk, out) : ParseBinary(chunk, out));
    if (range_grid_) range_grid_->Fill(chunk.first_index, out.size(), out);
    return Status::Ok();
  }

  // A Stanford range image (ply_range_grid.hpp): reads element `e`, the range_grid, so that every
  // vertex gets its grid cell, and makes the scan an indexed lattice of num_cols x num_rows.
  Status ReadRangeGrid(std::size_t e, std::optional<std::uint64_t> columns,
                       std::optional<std::uint64_t> rows) {
    const PlyElement& element = elements_[e];
    const PlyProperty* list = element.properties.size() == 1 ? &element.properties[0] : nullptr;
    if (!list || !list->list || IsFloat(list->type))
      return LineError(name_, element.line,
                       "a 'range_grid' element holds one list of integer vertex indices");
    ASBUILT_ASSIGN_OR_RETURN(PlyRangeGrid grid,
                             PlyRangeGrid::Create(name_, element.line, element.count, columns, rows,
                                                  elements_[vertex_element_].count));
    ASBUILT_RETURN_IF_ERROR(chunker_->Rewind());
    for (std::size_t k = 0; k < e; ++k)
      ASBUILT_RETURN_IF_ERROR(SkipElement(elements_[k]));
    std::vector<double> indices;
    for (std::uint64_t item = 0; item < element.count; ++item) {
      std::string where;
      ASBUILT_RETURN_IF_ERROR(ReadList(*list, element, item, indices, where));
      ASBUILT_RETURN_IF_ERROR(grid.Add(item, indices, where));
    }
    ASBUILT_RETURN_IF_ERROR(grid.Finish());
    header_.lattice = Lattice::kIndexed;
    header_.width = grid.columns();
    header_.height = grid.rows();
    range_grid_.emplace(std::move(grid));
    return Rewind();
  }

 private:
  const PlyProperty& Property(int index) const {
    return elements_[vertex_element_].properties[static_cast<std::size_t>(index)];
  }

  Status ParseAscii(const RawChunk& chunk, PointBatch& out) const {
    const PlyElement& vertex = elements_[vertex_element_];
    std::vector<std::string_view> fields;
    const int wanted[7] = {layout_.x,   layout_.y,     layout_.z,   layout_.intensity,
                           layout_.red, layout_.green, layout_.blue};
    return ForEachLine(
        chunk.bytes, chunk.first_line, [&](std::string_view line, std::uint64_t line_number) {
          SplitFields(line, 0, fields);
          if (fields.size() != vertex.properties.size())
            return LineError(name_, line_number,
                             "a vertex line has " + std::to_string(vertex.properties.size()) +
                                 " numbers, this one " + std::to_string(fields.size()));
          double v[7] = {};
          std::string problem;
          if (!ParseFiniteFields(fields, wanted, 7, v, problem))
            return LineError(name_, line_number, problem);
          if (!attribute_properties_.empty() &&
              !AsciiAttributes(fields, out.xyz.size() / 3, out, problem))
            return LineError(name_, line_number, problem);
          Append(v, out);
          return Status::Ok();
        });
  }

  Status ParseBinary(const RawChunk& chunk, PointBatch& out) const {
    const PlyElement& vertex = elements_[vertex_element_];
    const bool swap = (encoding_ == PlyEncoding::kBig) != (std::endian::native == std::endian::big);
    const auto* data = reinterpret_cast<const std::uint8_t*>(chunk.bytes.data());
    const auto n = static_cast<std::size_t>(chunk.count);
    const PlyProperty &px = Property(layout_.x), &py = Property(layout_.y),
                      &pz = Property(layout_.z);
    // The common layouts (native-order float or double coordinates) load without the type switch.
    const bool same = !swap && px.type == py.type && px.type == pz.type;
    const bool doubles = same && px.type == PlyType::kFloat64;
    const bool floats = same && px.type == PlyType::kFloat32;
    const bool has_intensity = layout_.intensity >= 0;
    const PlyProperty* pi = has_intensity ? &Property(layout_.intensity) : nullptr;
    const PlyProperty* colour[3] = {nullptr, nullptr, nullptr};
    if (header_.has_colour) {
      colour[0] = &Property(layout_.red);
      colour[1] = &Property(layout_.green);
      colour[2] = &Property(layout_.blue);
      out.rgb.resize(3 * n);
    }
    out.xyz.resize(3 * n);
    out.intensity.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const std::uint8_t* record = data + i * vertex.fixed_size;
      double v[3];
      if (doubles) {
        std::memcpy(&v[0], record + px.offset, 8);
        std::memcpy(&v[1], record + py.offset, 8);
        std::memcpy(&v[2], record + pz.offset, 8);
      } else if (floats) {
        float f[3];
        std::memcpy(&f[0], record + px.offset, 4);
        std::memcpy(&f[1], record + py.offset, 4);
        std::memcpy(&f[2], record + pz.offset, 4);
        v[0] = f[0];
        v[1] = f[1];
        v[2] = f[2];
      } else {
        v[0] = LoadScalar(record + px.offset, px.type, swap);
        v[1] = LoadScalar(record + py.offset, py.type, swap);
        v[2] = LoadScalar(record + pz.offset, pz.type, swap);
      }
      const double intensity = pi ? LoadScalar(record + pi->offset, pi->type, swap) : 0.0;
      if (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]) ||
          !std::isfinite(intensity))
        return Status::BadInput(name_ + ": byte " +
                                std::to_string(chunk.first_offset + i * vertex.fixed_size) +
                                ": vertex " + std::to_string(chunk.first_index + i) +
                                ": non-finite number (NaN or Inf)");
      std::memcpy(&out.xyz[3 * i], v, sizeof v);
      out.intensity[i] = pi ? IntensityOf(intensity, pi->type) : 0.5f;
      if (colour[0])
        for (int c = 0; c < 3; ++c)
          out.rgb[3 * i + static_cast<std::size_t>(c)] = ColourOf(
              LoadScalar(record + colour[c]->offset, colour[c]->type, swap), colour[c]->type);
      if (!attribute_properties_.empty()) BinaryAttributes(record, swap, out, i);
    }
    return Status::Ok();
  }

  // Every scalar vertex property the reader does not use for xyz, intensity or colour is an
  // attribute of its name and type.
  void DeclareAttributes() {
    const int used[7] = {layout_.x,   layout_.y,     layout_.z,   layout_.intensity,
                         layout_.red, layout_.green, layout_.blue};
    constexpr ChannelType kTypes[8] = {
        ChannelType::kInt8,  ChannelType::kUint8,  ChannelType::kInt16,   ChannelType::kUint16,
        ChannelType::kInt32, ChannelType::kUint32, ChannelType::kFloat32, ChannelType::kFloat64};
    const auto& properties = elements_[vertex_element_].properties;
    for (std::size_t i = 0; i < properties.size(); ++i) {
      if (std::find(used, used + 7, static_cast<int>(i)) != used + 7) continue;
      const PlyProperty& p = properties[i];
      const std::string source = "PLY property '" + p.name + "'";
      if (header_.attributes.Add(p.name, kTypes[static_cast<int>(p.type)], 1, source))
        attribute_properties_.push_back(static_cast<int>(i));
      else
        header_.not_kept.push_back(source + ": a repeated name or too many properties");
    }
  }

  // The attributes of binary vertex i (from its record), swapped to the host's order.
  void BinaryAttributes(const std::uint8_t* record, bool swap, PointBatch& out,
                        std::size_t i) const {
    const AttributeLayout& layout = header_.attributes;
    std::uint8_t* to = out.attributes.data() + layout.record_bytes() * i;
    for (std::size_t k = 0; k < attribute_properties_.size(); ++k) {
      const PlyProperty& p = Property(attribute_properties_[k]);
      const std::size_t bytes = SizeOf(p.type);
      std::uint8_t* at = to + layout.fields()[k].offset;
      std::memcpy(at, record + p.offset, bytes);
      if (swap) std::reverse(at, at + bytes);
    }
  }

  // The attributes of the ascii vertex that is point `i` of the batch, from its fields.
  bool AsciiAttributes(const std::vector<std::string_view>& fields, std::size_t i, PointBatch& out,
                       std::string& problem) const {
    std::vector<double> values(attribute_properties_.size());
    if (!ParseFiniteFields(fields, attribute_properties_.data(), static_cast<int>(values.size()),
                           values.data(), problem))
      return false;
    const AttributeLayout& layout = header_.attributes;
    std::uint8_t* to = out.attributes.data() + layout.record_bytes() * i;
    for (std::size_t k = 0; k < values.size(); ++k)
      PutAttributeAs(to, layout.fields()[k], values[k]);
    return true;
  }

  void Append(const double v[7], PointBatch& out) const {
    out.xyz.insert(out.xyz.end(), {v[0], v[1], v[2]});
    out.intensity.push_back(
        layout_.intensity >= 0 ? IntensityOf(v[3], Property(layout_.intensity).type) : 0.5f);
    if (header_.has_colour) {
      for (int c = 0; c < 3; ++c) {
        const int index = c == 0 ? layout_.red : c == 1 ? layout_.green : layout_.blue;
        out.rgb.push_back(ColourOf(v[4 + c], Property(index).type));
      }
    }
  }

  // Reads past one whole element (ascii: one line per item).
  Status SkipElement(const PlyElement& element) {
    TextSource* text = chunker_->text();
    ByteSource* bytes = chunker_->bytes();
    if (text) {
      std::string_view line;
      Status status;
      for (std::uint64_t i = 0; i < element.count; ++i)
        if (!text->NextLine(line, &status)) {
          ASBUILT_RETURN_IF_ERROR(status);
          return Status::BadInput(name_ + ": line " + std::to_string(text->line_number()) +
                                  ": file ends after " + std::to_string(i) + " of the " +
                                  std::to_string(element.count) + " '" + element.name +
                                  "' elements that the header declares");
        }
      return Status::Ok();
    }
    if (!element.has_list) {
      // The size was checked against the file at open, so this does not overflow.
      return bytes->Skip(element.count * element.fixed_size,
                         ("the '" + element.name + "' elements").c_str());
    }
    std::string scratch;
    const std::string what = "the '" + element.name + "' elements";
    const bool swap = (encoding_ == PlyEncoding::kBig) != (std::endian::native == std::endian::big);
    for (std::uint64_t i = 0; i < element.count; ++i) {
      for (const PlyProperty& property : element.properties) {
        if (!property.list) {
          ASBUILT_RETURN_IF_ERROR(bytes->Skip(SizeOf(property.type), what.c_str()));
          continue;
        }
        const std::uint64_t at = bytes->offset();
        ASBUILT_RETURN_IF_ERROR(bytes->Read(SizeOf(property.count_type), scratch, what.c_str()));
        const double length = LoadScalar(reinterpret_cast<const std::uint8_t*>(scratch.data()),
                                         property.count_type, swap);
        if (!(length >= 0) || length != std::floor(length))
          return Status::BadInput(name_ + ": byte " + std::to_string(at) + ": list length " +
                                  std::to_string(length) + " in '" + element.name +
                                  "' is not a count");
        ASBUILT_RETURN_IF_ERROR(
            bytes->Skip(static_cast<std::uint64_t>(length) * SizeOf(property.type), what.c_str()));
      }
    }
    return Status::Ok();
  }

  // Item `item` of `element`, one list property: its values, and where it was ("line N", "byte B").
  Status ReadList(const PlyProperty& list, const PlyElement& element, std::uint64_t item,
                  std::vector<double>& values, std::string& where) {
    values.clear();
    if (TextSource* text = chunker_->text()) {
      where = "line " + std::to_string(text->line_number());
      std::string_view line;
      Status status;
      if (!text->NextLine(line, &status)) {
        ASBUILT_RETURN_IF_ERROR(status);
        return Status::BadInput(name_ + ": " + where + ": file ends after " + std::to_string(item) +
                                " of the " + std::to_string(element.count) + " '" + element.name +
                                "' elements that the header declares");
      }
      std::vector<std::string_view> fields;
      SplitFields(line, 0, fields);
      double length = -1;
      if (fields.empty() || !ParseNumber(fields[0], length) || !(length >= 0) ||
          length != std::floor(length) || static_cast<double>(fields.size()) != length + 1)
        return Status::BadInput(name_ + ": " + where + ": a '" + element.name +
                                "' item is a count and that many indices");
      for (std::size_t f = 1; f < fields.size(); ++f) {
        double value = 0;
        if (!ParseNumber(fields[f], value))
          return Status::BadInput(name_ + ": " + where + ": " + ShownText(fields[f]) +
                                  " is not a number");
        values.push_back(value);
      }
      return Status::Ok();
    }
    ByteSource* bytes = chunker_->bytes();
    where = "byte " + std::to_string(bytes->offset());
    const bool swap = (encoding_ == PlyEncoding::kBig) != (std::endian::native == std::endian::big);
    const std::string what = "the '" + element.name + "' elements";
    std::string scratch;
    ASBUILT_RETURN_IF_ERROR(bytes->Read(SizeOf(list.count_type), scratch, what.c_str()));
    const double length =
        LoadScalar(reinterpret_cast<const std::uint8_t*>(scratch.data()), list.count_type, swap);
    if (!(length >= 0) || length != std::floor(length))
      return Status::BadInput(name_ + ": " + where + ": list length " + std::to_string(length) +
                              " in '" + element.name + "' is not a count");
    const std::size_t size = SizeOf(list.type);
    ASBUILT_RETURN_IF_ERROR(
        bytes->Read(static_cast<std::size_t>(length) * size, scratch, what.c_str()));
    for (std::size_t k = 0; k < static_cast<std::size_t>(length); ++k)
      values.push_back(LoadScalar(reinterpret_cast<const std::uint8_t*>(scratch.data()) + k * size,
                                  list.type, swap));
    return Status::Ok();
  }

  Status CheckEnd() {
    if (TextSource* text = chunker_->text()) {
      ASBUILT_ASSIGN_OR_RETURN(bool at_end, text->AtEndIgnoringBlankLines());
      if (!at_end)
        return Status::BadInput(name_ + ": line " + std::to_string(text->line_number()) +
                                ": more data than the header declares");
      return Status::Ok();
    }
    const ByteSource& bytes = *chunker_->bytes();
    if (bytes.remaining() != 0)
      return Status::BadInput(name_ + ": byte " + std::to_string(bytes.offset()) + ": " +
                              std::to_string(bytes.remaining()) +
                              " bytes more than the header declares");
    return Status::Ok();
  }

  std::string path_, name_;
  PlyEncoding encoding_;
  std::vector<PlyElement> elements_;
  std::size_t vertex_element_;
  VertexLayout layout_;
  std::uint64_t data_offset_, header_lines_;
  std::vector<int> attribute_properties_;  // vertex properties kept as attributes, in order
  std::optional<RecordChunker> chunker_;
  bool tail_checked_ = false;
  std::optional<PlyRangeGrid> range_grid_;
};

std::string Lower(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// What the header declares.
struct PlyHeader {
  std::optional<PlyEncoding> encoding;
  std::vector<PlyElement> elements;
  std::uint64_t lines = 0;                          // of the header, end_header included
  std::uint64_t data_offset = 0;                    // of the first element
  std::optional<std::uint64_t> num_cols, num_rows;  // obj_info of a Stanford range image
};

// `obj_info num_cols N` / `obj_info num_rows N` (a range image's grid); other obj_info is free
// text and ignored.
void ParseObjInfo(const std::vector<std::string_view>& fields, PlyHeader& header) {
  double value = 0;
  if (fields.size() != 3 || !ParseNumber(fields[2], value) || !(value >= 0) ||
      value != std::floor(value) || value > 4e9)
    return;
  if (fields[1] == "num_cols") header.num_cols = static_cast<std::uint64_t>(value);
  if (fields[1] == "num_rows") header.num_rows = static_cast<std::uint64_t>(value);
}

// One header line of `fields` (a keyword first) into `header`; `end` at end_header. The problem,
// if any, in `problem`.
bool ParseHeaderLine(const std::vector<std::string_view>& fields, const std::string& line,
                     std::uint64_t number, PlyHeader& header, bool& end, std::string& problem) {
  const std::string_view keyword = fields[0];
  auto fail = [&](std::string text) {
    problem = std::move(text);
    return false;
  };
  if (keyword == "end_header") {
    end = true;
    return true;
  }
  if (keyword == "comment") return true;
  if (keyword == "obj_info") {
    ParseObjInfo(fields, header);
    return true;
  }
  if (keyword == "format") {
    if (fields.size() != 3) return fail("'format' needs an encoding and a version");
    if (fields[1] == "ascii")
      header.encoding = PlyEncoding::kAscii;
    else if (fields[1] == "binary_little_endian")
      header.encoding = PlyEncoding::kLittle;
    else if (fields[1] == "binary_big_endian")
      header.encoding = PlyEncoding::kBig;
    else
      return fail("unknown PLY format " + ShownText(fields[1]));
    if (fields[2] != "1.0") return fail("PLY version " + ShownText(fields[2]) + " is not 1.0");
    return true;
  }
  if (keyword == "element") {
    double count = 0;
    if (fields.size() != 3 || !ParseNumber(fields[2], count) || !(count >= 0) ||
        count != std::floor(count) || count > 1.8e19)
      return fail("'element' needs a name and a non-negative integer count");
    PlyElement element;
    element.name = std::string(fields[1]);
    element.count = static_cast<std::uint64_t>(count);
    element.line = number;
    header.elements.push_back(std::move(element));
    return true;
  }
  if (keyword != "property") return fail("unknown PLY header line '" + line.substr(0, 60) + "'");
  if (header.elements.empty()) return fail("'property' before any 'element'");
  PlyProperty property;
  PlyElement& element = header.elements.back();
  if (fields.size() == 5 && fields[1] == "list") {
    if (!ParseType(fields[2], property.count_type) || IsFloat(property.count_type) ||
        !ParseType(fields[3], property.type))
      return fail("bad list property types " +
                  ShownText(std::string(fields[2]) + " " + std::string(fields[3])));
    property.list = true;
    property.name = std::string(fields[4]);
    element.has_list = true;
    element.fixed_size += SizeOf(property.count_type);  // the length, at least
  } else if (fields.size() == 3) {
    if (!ParseType(fields[1], property.type))
      return fail("unknown property type " + ShownText(fields[1]));
    property.name = std::string(fields[2]);
    property.offset = element.fixed_size;
    element.fixed_size += SizeOf(property.type);
  } else {
    return fail("'property' needs a type and a name");
  }
  element.properties.push_back(std::move(property));
  return true;
}

Result<PlyHeader> ReadPlyHeader(ByteSource& source, const std::string& name) {
  std::string line;
  std::uint64_t number = 1;
  ASBUILT_ASSIGN_OR_RETURN(bool have, source.ReadLine(line));
  if (!have || line != "ply")
    return LineError(name, number, "a PLY file starts with the line 'ply'");
  PlyHeader header;
  std::vector<std::string_view> fields;
  std::string problem;
  for (bool end = false; !end;) {
    ++number;
    ASBUILT_ASSIGN_OR_RETURN(have, source.ReadLine(line));
    if (!have) return LineError(name, number, "file ends inside the PLY header (no end_header)");
    SplitFields(line, 0, fields);
    if (fields.empty()) continue;
    if (!ParseHeaderLine(fields, line, number, header, end, problem))
      return LineError(name, number, problem);
  }
  header.lines = number;
  header.data_offset = source.offset();
  if (!header.encoding) return LineError(name, number, "the PLY header has no 'format' line");
  return header;
}

// Which of the vertex element's properties the reader uses.
Result<VertexLayout> LayoutOf(const PlyElement& vertex, const std::string& name) {
  if (vertex.has_list)
    return LineError(name, vertex.line, "the vertex element has a list property");
  VertexLayout layout;
  for (std::size_t i = 0; i < vertex.properties.size(); ++i) {
    const std::string key = Lower(vertex.properties[i].name);
    const int index = static_cast<int>(i);
    if (key == "x")
      layout.x = index;
    else if (key == "y")
      layout.y = index;
    else if (key == "z")
      layout.z = index;
    else if ((key == "intensity" || key == "scalar_intensity" || key == "reflectance") &&
             layout.intensity < 0)
      layout.intensity = index;
    else if (key == "red" || key == "r" || key == "diffuse_red")
      layout.red = index;
    else if (key == "green" || key == "g" || key == "diffuse_green")
      layout.green = index;
    else if (key == "blue" || key == "b" || key == "diffuse_blue")
      layout.blue = index;
  }
  if (layout.x < 0 || layout.y < 0 || layout.z < 0)
    return LineError(name, vertex.line, "the vertex element lacks an x, y or z property");
  if ((layout.red >= 0) != (layout.green >= 0) || (layout.red >= 0) != (layout.blue >= 0))
    return LineError(name, vertex.line,
                     "the vertex element has some but not all of red, green, blue");
  return layout;
}

// Every element needs at least this many bytes: checked before reading or allocating anything,
// so a header that declares 10^10 vertices over a tiny body fails at once.
Status CheckSizes(const PlyHeader& header, std::uint64_t file_size, const std::string& name) {
  const double available = static_cast<double>(file_size - header.data_offset);
  double needed = 0;
  for (const PlyElement& element : header.elements) {
    const double per_item = *header.encoding == PlyEncoding::kAscii
                                ? 2.0 * static_cast<double>(element.properties.size())
                                : static_cast<double>(element.fixed_size);
    const double bytes = static_cast<double>(element.count) * per_item;
    if (needed + bytes > available + 1)  // + 1: the last ascii line may lack its newline
      return LineError(
          name, element.line,
          "the header declares " + std::to_string(element.count) + " '" + element.name +
              "' elements, at least " + std::to_string(static_cast<std::uint64_t>(bytes)) +
              " bytes, but only " + std::to_string(static_cast<std::uint64_t>(available)) +
              " bytes follow the header" + (needed > 0 ? " and the elements before it" : ""));
    needed += bytes;
  }
  return Status::Ok();
}

}  // namespace

Result<std::unique_ptr<PointReader>> OpenPlyReader(const std::string& path,
                                                   const std::string& name) {
  ASBUILT_ASSIGN_OR_RETURN(ByteSource source, ByteSource::Open(path, name));
  ASBUILT_ASSIGN_OR_RETURN(PlyHeader header, ReadPlyHeader(source, name));
  std::size_t vertex_element = header.elements.size();
  for (std::size_t e = 0; e < header.elements.size(); ++e)
    if (header.elements[e].name == "vertex") vertex_element = e;
  if (vertex_element == header.elements.size())
    return Status::BadInput(name + ": the PLY header declares no 'vertex' element");
  ASBUILT_ASSIGN_OR_RETURN(const VertexLayout layout,
                           LayoutOf(header.elements[vertex_element], name));
  ASBUILT_RETURN_IF_ERROR(CheckSizes(header, source.size(), name));
  std::optional<std::size_t> range_grid;
  for (std::size_t e = 0; e < header.elements.size(); ++e)
    if (header.elements[e].name == "range_grid") range_grid = e;
  const auto num_cols = header.num_cols, num_rows = header.num_rows;
  auto reader =
      std::make_unique<PlyReader>(path, name, *header.encoding, std::move(header.elements),
                                  vertex_element, layout, header.data_offset, header.lines);
  ASBUILT_RETURN_IF_ERROR(reader->OpenBody());
  if (range_grid) ASBUILT_RETURN_IF_ERROR(reader->ReadRangeGrid(*range_grid, num_cols, num_rows));
  return std::unique_ptr<PointReader>(std::move(reader));
}

}  // namespace asbuilt
