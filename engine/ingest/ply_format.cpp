#include "engine/ingest/ply_format.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/ingest/byte_source.hpp"
#include "engine/ingest/text_numbers.hpp"
#include "engine/ingest/text_source.hpp"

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
  }

  Status OpenBody() {
    if (encoding_ == PlyEncoding::kAscii) {
      ASBUILT_ASSIGN_OR_RETURN(TextSource text, TextSource::Open(path_));
      text_ = std::make_unique<TextSource>(std::move(text));
    } else {
      ASBUILT_ASSIGN_OR_RETURN(ByteSource bytes, ByteSource::Open(path_, name_));
      bytes_ = std::make_unique<ByteSource>(std::move(bytes));
    }
    return Rewind();
  }

  Status Rewind() override {
    left_ = elements_[vertex_element_].count;
    next_index_ = 0;
    if (text_) {
      ASBUILT_RETURN_IF_ERROR(text_->Seek(data_offset_, header_lines_));
    } else {
      ASBUILT_RETURN_IF_ERROR(bytes_->Seek(data_offset_));
    }
    for (std::size_t e = 0; e < vertex_element_; ++e)
      ASBUILT_RETURN_IF_ERROR(SkipElement(elements_[e]));
    return Status::Ok();
  }

  std::uint64_t data_bytes() const override {
    return (text_ ? text_->size_bytes() : bytes_->size()) - data_offset_;
  }

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) override {
    const PlyElement& vertex = elements_[vertex_element_];
    if (left_ == 0) {
      if (!tail_checked_) {
        for (std::size_t e = vertex_element_ + 1; e < elements_.size(); ++e)
          ASBUILT_RETURN_IF_ERROR(SkipElement(elements_[e]));
        ASBUILT_RETURN_IF_ERROR(CheckEnd());
        tail_checked_ = true;
      }
      return false;
    }
    chunk.first_index = next_index_;
    if (text_) {
      chunk.first_line = text_->line_number();
      chunk.first_offset = text_->offset();
      ASBUILT_ASSIGN_OR_RETURN(chunk.count, text_->TakeLines(left_, max_bytes, chunk.bytes));
      if (chunk.count == 0)
        return Status::BadInput(name_ + ": line " + std::to_string(text_->line_number()) +
                                ": file ends after " + std::to_string(vertex.count - left_) +
                                " of the " + std::to_string(vertex.count) +
                                " vertices that the header declares");
      chunk.end_offset = text_->offset();
    } else {
      const std::uint64_t fit = std::max<std::uint64_t>(1, max_bytes / vertex.fixed_size);
      chunk.count = std::min(left_, fit);
      chunk.first_offset = bytes_->offset();
      ASBUILT_RETURN_IF_ERROR(
          bytes_->Read(static_cast<std::size_t>(chunk.count) * vertex.fixed_size, chunk.bytes,
                       "the vertex data"));
      chunk.end_offset = bytes_->offset();
    }
    left_ -= chunk.count;
    next_index_ += chunk.count;
    return true;
  }

  Status ParseChunk(const RawChunk& chunk, PointBatch& out) const override {
    out.Clear();
    const auto n = static_cast<std::size_t>(chunk.count);
    out.xyz.reserve(3 * n);
    out.intensity.reserve(n);
    out.valid.assign(n, 1);
    if (header_.has_colour) out.rgb.reserve(3 * n);
    return text_ ? ParseAscii(chunk, out) : ParseBinary(chunk, out);
  }

 private:
  const PlyProperty& Property(int index) const {
    return elements_[vertex_element_].properties[static_cast<std::size_t>(index)];
  }

  Status ParseAscii(const RawChunk& chunk, PointBatch& out) const {
    const PlyElement& vertex = elements_[vertex_element_];
    std::vector<std::string_view> fields;
    std::string_view text = chunk.bytes;
    std::uint64_t line_number = chunk.first_line;
    const int wanted[7] = {layout_.x,   layout_.y,     layout_.z,   layout_.intensity,
                           layout_.red, layout_.green, layout_.blue};
    for (std::size_t pos = 0; pos < text.size(); ++line_number) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      const std::string_view line = text.substr(pos, end - pos);
      pos = end + 1;
      auto error = [&](const std::string& problem) {
        return Status::BadInput(name_ + ": line " + std::to_string(line_number) + ": " + problem);
      };
      SplitFields(line, 0, fields);
      if (fields.size() != vertex.properties.size())
        return error("a vertex line has " + std::to_string(vertex.properties.size()) +
                     " numbers, this one " + std::to_string(fields.size()));
      double v[7] = {};
      for (int k = 0; k < 7; ++k) {
        if (wanted[k] < 0) continue;
        const std::string_view field = fields[static_cast<std::size_t>(wanted[k])];
        if (!ParseNumber(field, v[k])) return error("'" + std::string(field) + "' is not a number");
        if (!std::isfinite(v[k])) return error("non-finite number (NaN or Inf)");
      }
      if (Status s = Append(v, out); !s.ok()) return error(s.message());
    }
    return Status::Ok();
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
    }
    return Status::Ok();
  }

  Status Append(const double v[7], PointBatch& out) const {
    out.xyz.insert(out.xyz.end(), {v[0], v[1], v[2]});
    out.intensity.push_back(
        layout_.intensity >= 0 ? IntensityOf(v[3], Property(layout_.intensity).type) : 0.5f);
    if (header_.has_colour) {
      for (int c = 0; c < 3; ++c) {
        const int index = c == 0 ? layout_.red : c == 1 ? layout_.green : layout_.blue;
        out.rgb.push_back(ColourOf(v[4 + c], Property(index).type));
      }
    }
    return Status::Ok();
  }

  // Reads past one whole element (ascii: one line per item).
  Status SkipElement(const PlyElement& element) {
    if (text_) {
      std::string_view line;
      Status status;
      for (std::uint64_t i = 0; i < element.count; ++i)
        if (!text_->NextLine(line, &status)) {
          ASBUILT_RETURN_IF_ERROR(status);
          return Status::BadInput(name_ + ": line " + std::to_string(text_->line_number()) +
                                  ": file ends after " + std::to_string(i) + " of the " +
                                  std::to_string(element.count) + " '" + element.name +
                                  "' elements that the header declares");
        }
      return Status::Ok();
    }
    if (!element.has_list) {
      // The size was checked against the file at open, so this does not overflow.
      return bytes_->Skip(element.count * element.fixed_size,
                          ("the '" + element.name + "' elements").c_str());
    }
    std::string scratch;
    const std::string what = "the '" + element.name + "' elements";
    const bool swap = (encoding_ == PlyEncoding::kBig) != (std::endian::native == std::endian::big);
    for (std::uint64_t i = 0; i < element.count; ++i) {
      for (const PlyProperty& property : element.properties) {
        if (!property.list) {
          ASBUILT_RETURN_IF_ERROR(bytes_->Skip(SizeOf(property.type), what.c_str()));
          continue;
        }
        const std::uint64_t at = bytes_->offset();
        ASBUILT_RETURN_IF_ERROR(bytes_->Read(SizeOf(property.count_type), scratch, what.c_str()));
        const double length = LoadScalar(reinterpret_cast<const std::uint8_t*>(scratch.data()),
                                         property.count_type, swap);
        if (!(length >= 0) || length != std::floor(length))
          return Status::BadInput(name_ + ": byte " + std::to_string(at) + ": list length " +
                                  std::to_string(length) + " in '" + element.name +
                                  "' is not a count");
        ASBUILT_RETURN_IF_ERROR(
            bytes_->Skip(static_cast<std::uint64_t>(length) * SizeOf(property.type), what.c_str()));
      }
    }
    return Status::Ok();
  }

  Status CheckEnd() {
    if (text_) {
      ASBUILT_ASSIGN_OR_RETURN(bool at_end, text_->AtEndIgnoringBlankLines());
      if (!at_end)
        return Status::BadInput(name_ + ": line " + std::to_string(text_->line_number()) +
                                ": more data than the header declares");
      return Status::Ok();
    }
    if (bytes_->remaining() != 0)
      return Status::BadInput(name_ + ": byte " + std::to_string(bytes_->offset()) + ": " +
                              std::to_string(bytes_->remaining()) +
                              " bytes more than the header declares");
    return Status::Ok();
  }

  std::string path_, name_;
  PlyEncoding encoding_;
  std::vector<PlyElement> elements_;
  std::size_t vertex_element_;
  VertexLayout layout_;
  std::uint64_t data_offset_, header_lines_;
  std::unique_ptr<TextSource> text_;
  std::unique_ptr<ByteSource> bytes_;
  std::uint64_t left_ = 0, next_index_ = 0;
  bool tail_checked_ = false;
};

std::string Lower(std::string_view text) {
  std::string out(text);
  for (char& c : out)
    c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

}  // namespace

Result<std::unique_ptr<PointReader>> OpenPlyReader(const std::string& path,
                                                   const std::string& name) {
  ASBUILT_ASSIGN_OR_RETURN(ByteSource header, ByteSource::Open(path, name));
  std::string line;
  std::uint64_t number = 0;
  auto error = [&](const std::string& problem) {
    return Status::BadInput(name + ": line " + std::to_string(number) + ": " + problem);
  };
  auto next = [&]() -> Result<bool> {
    ++number;
    return header.ReadLine(line);
  };
  ASBUILT_ASSIGN_OR_RETURN(bool have, next());
  if (!have || line != "ply") return error("a PLY file starts with the line 'ply'");
  std::vector<PlyElement> elements;
  std::optional<PlyEncoding> encoding;
  std::vector<std::string_view> fields;
  while (true) {
    ASBUILT_ASSIGN_OR_RETURN(have, next());
    if (!have) return error("file ends inside the PLY header (no end_header)");
    SplitFields(line, 0, fields);
    if (fields.empty()) continue;
    const std::string_view keyword = fields[0];
    if (keyword == "end_header") break;
    if (keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      if (fields.size() != 3) return error("'format' needs an encoding and a version");
      if (fields[1] == "ascii")
        encoding = PlyEncoding::kAscii;
      else if (fields[1] == "binary_little_endian")
        encoding = PlyEncoding::kLittle;
      else if (fields[1] == "binary_big_endian")
        encoding = PlyEncoding::kBig;
      else
        return error("unknown PLY format '" + std::string(fields[1]) + "'");
      if (fields[2] != "1.0")
        return error("PLY version '" + std::string(fields[2]) + "' is not 1.0");
      continue;
    }
    if (keyword == "element") {
      double count = 0;
      if (fields.size() != 3 || !ParseNumber(fields[2], count) || !(count >= 0) ||
          count != std::floor(count) || count > 1.8e19)
        return error("'element' needs a name and a non-negative integer count");
      PlyElement element;
      element.name = std::string(fields[1]);
      element.count = static_cast<std::uint64_t>(count);
      element.line = number;
      elements.push_back(std::move(element));
      continue;
    }
    if (keyword == "property") {
      if (elements.empty()) return error("'property' before any 'element'");
      PlyProperty property;
      PlyElement& element = elements.back();
      if (fields.size() == 5 && fields[1] == "list") {
        if (!ParseType(fields[2], property.count_type) || IsFloat(property.count_type) ||
            !ParseType(fields[3], property.type))
          return error("bad list property types '" + std::string(fields[2]) + " " +
                       std::string(fields[3]) + "'");
        property.list = true;
        property.name = std::string(fields[4]);
        element.has_list = true;
        element.fixed_size += SizeOf(property.count_type);  // the length, at least
      } else if (fields.size() == 3) {
        if (!ParseType(fields[1], property.type))
          return error("unknown property type '" + std::string(fields[1]) + "'");
        property.name = std::string(fields[2]);
        property.offset = element.fixed_size;
        element.fixed_size += SizeOf(property.type);
      } else {
        return error("'property' needs a type and a name");
      }
      element.properties.push_back(std::move(property));
      continue;
    }
    return error("unknown PLY header line '" + line.substr(0, 60) + "'");
  }
  const std::uint64_t header_lines = number;
  if (!encoding) return error("the PLY header has no 'format' line");
  std::size_t vertex_element = elements.size();
  for (std::size_t e = 0; e < elements.size(); ++e)
    if (elements[e].name == "vertex") vertex_element = e;
  if (vertex_element == elements.size())
    return Status::BadInput(name + ": the PLY header declares no 'vertex' element");
  const PlyElement& vertex = elements[vertex_element];
  number = vertex.line;
  if (vertex.has_list) return error("the vertex element has a list property");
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
    return error("the vertex element lacks an x, y or z property");
  if ((layout.red >= 0) != (layout.green >= 0) || (layout.red >= 0) != (layout.blue >= 0))
    return error("the vertex element has some but not all of red, green, blue");

  // Every element needs at least this many bytes: check before reading or allocating anything.
  const std::uint64_t data_offset = header.offset();
  const double available = static_cast<double>(header.size() - data_offset);
  double needed = 0;
  for (const PlyElement& element : elements) {
    const double per_item = *encoding == PlyEncoding::kAscii
                                ? 2.0 * static_cast<double>(element.properties.size())
                                : static_cast<double>(element.fixed_size);
    const double bytes = static_cast<double>(element.count) * per_item;
    if (needed + bytes > available + 1) {  // + 1: the last ascii line may lack its newline
      number = element.line;
      return error("the header declares " + std::to_string(element.count) + " '" + element.name +
                   "' elements, at least " + std::to_string(static_cast<std::uint64_t>(bytes)) +
                   " bytes, but only " + std::to_string(static_cast<std::uint64_t>(available)) +
                   " bytes follow the header" + (needed > 0 ? " and the elements before it" : ""));
    }
    needed += bytes;
  }
  auto reader = std::make_unique<PlyReader>(path, name, *encoding, std::move(elements),
                                            vertex_element, layout, data_offset, header_lines);
  ASBUILT_RETURN_IF_ERROR(reader->OpenBody());
  return std::unique_ptr<PointReader>(std::move(reader));
}

}  // namespace asbuilt
