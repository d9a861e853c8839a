#include "engine/ingest/formats/pcd_format.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>

#include "engine/ingest/formats/record_chunker.hpp"
#include "engine/ingest/sources/lzf.hpp"
#include "engine/ingest/sources/text_numbers.hpp"

namespace asbuilt {
namespace {

enum class PcdData { kAscii, kBinary, kCompressed };

struct PcdField {
  std::string name;
  std::size_t size = 4;
  char type = 'F';
  std::size_t count = 1;
  std::size_t offset = 0;  // in a binary record
  std::size_t token = 0;   // first ascii token
};

// PCD binary data is written in the machine's order, which is little-endian everywhere PCL runs;
// this reader assumes a little-endian host too.
static_assert(std::endian::native == std::endian::little);

double LoadValue(const std::uint8_t* p, const PcdField& field) {
  auto load = [p](auto value) {
    std::memcpy(&value, p, sizeof value);
    return value;
  };
  if (field.type == 'F') {
    if (field.size == 4) return std::bit_cast<float>(load(std::uint32_t{}));
    return std::bit_cast<double>(load(std::uint64_t{}));
  }
  const bool is_signed = field.type == 'I';
  switch (field.size) {
    case 1:
      return is_signed ? static_cast<double>(static_cast<std::int8_t>(p[0])) : p[0];
    case 2:
      return is_signed ? static_cast<double>(static_cast<std::int16_t>(load(std::uint16_t{})))
                       : load(std::uint16_t{});
    case 4:
      return is_signed ? static_cast<double>(static_cast<std::int32_t>(load(std::uint32_t{})))
                       : load(std::uint32_t{});
    default:
      return is_signed ? static_cast<double>(static_cast<std::int64_t>(load(std::uint64_t{})))
                       : static_cast<double>(load(std::uint64_t{}));
  }
}

double IntegerMax(const PcdField& field) {
  const double bits = static_cast<double>(8 * field.size - (field.type == 'I' ? 1 : 0));
  return std::exp2(bits) - 1;
}

class PcdReader final : public PointReader {
 public:
  PcdReader(std::string path, std::string name, PcdData data, std::vector<PcdField> fields,
            std::uint64_t data_offset, std::uint64_t header_lines)
      : path_(std::move(path)),
        name_(std::move(name)),
        data_(data),
        fields_(std::move(fields)),
        data_offset_(data_offset),
        header_lines_(header_lines) {
    for (std::size_t i = 0; i < fields_.size(); ++i) {
      const PcdField& f = fields_[i];
      record_size_ += f.size * f.count;
      tokens_ += f.count;
      const int index = static_cast<int>(i);
      if (f.count != 1) continue;
      if (f.name == "x") x_ = index;
      if (f.name == "y") y_ = index;
      if (f.name == "z") z_ = index;
      if (f.name == "intensity") intensity_ = index;
      if ((f.name == "rgb" || f.name == "rgba") && f.size == 4) rgb_ = index;
    }
    DeclareAttributes();
  }

  int x() const { return x_; }
  int y() const { return y_; }
  int z() const { return z_; }
  int intensity() const { return intensity_; }
  int rgb() const { return rgb_; }
  std::size_t record_size() const { return record_size_; }
  CloudHeader& mutable_header() { return header_; }

  Status OpenBody(std::uint64_t memory_bytes) {
    header_.has_intensity = intensity_ >= 0;
    header_.intensity_is_float =
        intensity_ >= 0 && fields_[static_cast<std::size_t>(intensity_)].type == 'F';
    header_.has_colour = rgb_ >= 0;
    header_.invalid_reason = "no coordinates (NaN)";
    RecordChunker::Body body;
    body.name = name_;
    body.offset = data_offset_;
    body.lines = header_lines_;
    body.count = header_.points;
    body.record_bytes = record_size_;
    body.noun = "points";
    body.declared_by = "POINTS";
    body.what = "the point data";
    auto opened = data_ == PcdData::kAscii ? RecordChunker::OpenText(path_, std::move(body))
                                           : RecordChunker::OpenBinary(path_, std::move(body));
    if (!opened.ok()) return opened.status();
    chunker_.emplace(std::move(opened).value());
    if (data_ == PcdData::kAscii) return Status::Ok();
    ByteSource& bytes = *chunker_->bytes();
    const double needed = static_cast<double>(header_.points) * static_cast<double>(record_size_);
    auto where = [&](std::uint64_t at) { return name_ + ": byte " + std::to_string(at) + ": "; };
    if (data_ == PcdData::kBinary) {
      const auto available = static_cast<double>(bytes.remaining());
      if (needed != available)
        return Status::BadInput(where(data_offset_) + "POINTS " + std::to_string(header_.points) +
                                " of " + std::to_string(record_size_) + " bytes need " +
                                std::to_string(static_cast<std::uint64_t>(needed)) +
                                " bytes of binary data, the file " +
                                (needed > available ? "has only " : "has ") +
                                std::to_string(bytes.remaining()));
      return Status::Ok();
    }
    std::string sizes;
    ASBUILT_RETURN_IF_ERROR(bytes.Read(8, sizes, "the binary_compressed sizes"));
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, sizes.data(), 4);
    std::memcpy(&uncompressed, sizes.data() + 4, 4);
    if (static_cast<double>(uncompressed) != needed)
      return Status::BadInput(where(data_offset_ + 4) + "uncompressed size " +
                              std::to_string(uncompressed) + " is not POINTS " +
                              std::to_string(header_.points) + " x " +
                              std::to_string(record_size_) + " bytes");
    if (compressed > bytes.remaining())
      return Status::BadInput(where(data_offset_) + "compressed size " +
                              std::to_string(compressed) + " exceeds the " +
                              std::to_string(bytes.remaining()) + " bytes that follow");
    if (std::uint64_t{compressed} + uncompressed > memory_bytes)
      return Status::InvalidArgument(
          name_ + ": binary_compressed data needs " +
          std::to_string((std::uint64_t{compressed} + uncompressed) >> 20) +
          " MiB to decompress, more than the memory budget allows; raise --memory");
    std::string packed;
    ASBUILT_RETURN_IF_ERROR(bytes.Read(compressed, packed, "the compressed data"));
    auto unpacked = std::make_shared<std::vector<std::uint8_t>>(uncompressed);
    const std::string problem = LzfDecompress(
        {reinterpret_cast<const std::uint8_t*>(packed.data()), packed.size()}, *unpacked);
    if (!problem.empty()) return Status::BadInput(where(data_offset_ + 8) + problem);
    unpacked_ = std::move(unpacked);
    return Rewind();
  }

  std::uint64_t resident_bytes() const override { return unpacked_ ? unpacked_->size() : 0; }

  Status Rewind() override {
    // binary_compressed data is in memory: its chunks are counts of points, not bytes read.
    if (unpacked_) {
      left_ = header_.points;
      next_index_ = 0;
      return Status::Ok();
    }
    return chunker_->Rewind();
  }

  std::uint64_t data_bytes() const override { return chunker_->data_bytes(); }
  std::uint64_t data_offset() const override { return chunker_->data_offset(); }

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) override {
    if (!unpacked_) {
      if (TextSource* text = chunker_->text(); text && chunker_->left() == 0) {
        ASBUILT_ASSIGN_OR_RETURN(bool at_end, text->AtEndIgnoringBlankLines());
        if (!at_end)
          return Status::BadInput(name_ + ": line " + std::to_string(text->line_number()) +
                                  ": more points than POINTS " + std::to_string(header_.points));
        return false;
      }
      return chunker_->Next(chunk, max_bytes);
    }
    if (left_ == 0) return false;
    chunk.first_index = next_index_;
    chunk.count =
        std::min<std::uint64_t>(left_, std::max<std::size_t>(1, max_bytes / record_size_));
    // An offset in the file in proportion to the points, for progress.
    chunk.first_offset = chunk.end_offset =
        data_offset_ + chunker_->data_bytes() * (next_index_ + chunk.count) /
                           std::max<std::uint64_t>(1, header_.points);
    left_ -= chunk.count;
    next_index_ += chunk.count;
    return true;
  }

  Status ParseChunk(const RawChunk& chunk, PointBatch& out) const override {
    out.Clear();
    const auto n = static_cast<std::size_t>(chunk.count);
    out.xyz.reserve(3 * n);
    out.intensity.reserve(n);
    out.valid.reserve(n);
    if (header_.has_colour) out.rgb.reserve(3 * n);
    out.attributes.resize(header_.attributes.record_bytes() * n);
    if (chunker_->is_text()) return ParseAscii(chunk, out);
    for (std::size_t i = 0; i < n; ++i) {
      double v[5] = {0, 0, 0, 0.5, 0};
      const int wanted[5] = {x_, y_, z_, intensity_, rgb_};
      std::uint64_t at = 0;
      for (int k = 0; k < 5; ++k) {
        if (wanted[k] < 0) continue;
        const PcdField& field = fields_[static_cast<std::size_t>(wanted[k])];
        const std::uint8_t* p;
        if (data_ == PcdData::kBinary) {
          p = reinterpret_cast<const std::uint8_t*>(chunk.bytes.data()) + i * record_size_ +
              field.offset;
          at = chunk.first_offset + i * record_size_;
        } else {
          // Field-major: all values of field f follow those of the fields before it.
          const std::size_t base = field.offset * header_.points;
          p = unpacked_->data() + base + (chunk.first_index + i) * field.size;
          at = chunk.first_index + i;
        }
        if (k == 4) {
          std::uint32_t packed;
          std::memcpy(&packed, p, 4);
          v[4] = packed;
        } else {
          v[k] = LoadValue(p, field);
        }
      }
      if (Status s = Append(v, out); !s.ok())
        return Status::BadInput(name_ + ": " + (data_ == PcdData::kBinary ? "byte " : "point ") +
                                std::to_string(at) + ": " + s.message());
      if (!attribute_fields_.empty()) BinaryAttributes(chunk, i, out);
    }
    return Status::Ok();
  }

  // Every field other than x, y, z, intensity and rgb is an attribute of its name, type and
  // count; PCL's padding fields `_` and counts over 16 are not kept (said in the ingest output).
  void DeclareAttributes() {
    const int used[5] = {x_, y_, z_, intensity_, rgb_};
    for (std::size_t i = 0; i < fields_.size(); ++i) {
      if (std::find(used, used + 5, static_cast<int>(i)) != used + 5) continue;
      const PcdField& f = fields_[i];
      const std::string source = "PCD field '" + f.name + "'";
      const auto type = TypeOf(f);
      if (f.name == "_") {
        header_.not_kept.push_back(source + ": padding");
      } else if (!type || f.count > kMaxChannelComponents ||
                 !header_.attributes.Add(f.name, *type, static_cast<std::uint8_t>(f.count),
                                         source)) {
        header_.not_kept.push_back(source + " (" + std::to_string(f.count) + " x " + f.type +
                                   std::to_string(f.size) +
                                   "): more than 16 values, a repeated name or too many fields");
      } else {
        attribute_fields_.push_back(static_cast<int>(i));
      }
    }
  }

  static std::optional<ChannelType> TypeOf(const PcdField& f) {
    if (f.type == 'F') return f.size == 4 ? ChannelType::kFloat32 : ChannelType::kFloat64;
    const bool s = f.type == 'I';
    switch (f.size) {
      case 1:
        return s ? ChannelType::kInt8 : ChannelType::kUint8;
      case 2:
        return s ? ChannelType::kInt16 : ChannelType::kUint16;
      case 4:
        return s ? ChannelType::kInt32 : ChannelType::kUint32;
      case 8:
        return s ? ChannelType::kInt64 : ChannelType::kUint64;
    }
    return std::nullopt;
  }

  // Point i of a binary (record-major) or binary_compressed (field-major) chunk.
  void BinaryAttributes(const RawChunk& chunk, std::size_t i, PointBatch& out) const {
    const AttributeLayout& layout = header_.attributes;
    std::uint8_t* to = out.attributes.data() + layout.record_bytes() * i;
    for (std::size_t k = 0; k < attribute_fields_.size(); ++k) {
      const PcdField& f = fields_[static_cast<std::size_t>(attribute_fields_[k])];
      const std::size_t bytes = f.size * f.count;
      const std::uint8_t* p =
          data_ == PcdData::kBinary
              ? reinterpret_cast<const std::uint8_t*>(chunk.bytes.data()) + i * record_size_ +
                    f.offset
              : unpacked_->data() + f.offset * header_.points + (chunk.first_index + i) * bytes;
      std::memcpy(to + layout.fields()[k].offset, p, bytes);
    }
  }

  // The attributes of the ascii point just appended, from its line's tokens.
  Status AsciiAttributes(const std::vector<std::string_view>& tokens, PointBatch& out) const {
    const AttributeLayout& layout = header_.attributes;
    std::uint8_t* to = out.attributes.data() + layout.record_bytes() * (out.valid.size() - 1);
    for (std::size_t k = 0; k < attribute_fields_.size(); ++k) {
      const PcdField& f = fields_[static_cast<std::size_t>(attribute_fields_[k])];
      for (std::size_t c = 0; c < f.count; ++c) {
        const std::string_view token = tokens[f.token + c];
        double value = 0;
        if (!ParseNumber(token, value) || (f.type != 'F' && !std::isfinite(value)))
          return Status::BadInput("field '" + f.name + "': " + ShownText(token) +
                                  " is not a number");
        PutAttributeAs(to, layout.fields()[k], value, static_cast<std::uint8_t>(c));
      }
    }
    return Status::Ok();
  }

 private:
  Status Append(const double v[5], PointBatch& out) const {
    const bool nan = std::isnan(v[0]) || std::isnan(v[1]) || std::isnan(v[2]);
    if (!nan && (!std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2])))
      return Status::BadInput("infinite coordinate");
    if (!nan && !std::isfinite(v[3])) return Status::BadInput("non-finite intensity");
    out.valid.push_back(nan ? 0 : 1);
    out.xyz.insert(out.xyz.end(), {nan ? 0.0 : v[0], nan ? 0.0 : v[1], nan ? 0.0 : v[2]});
    float intensity = 0.5f;
    if (intensity_ >= 0 && !nan) {
      const PcdField& field = fields_[static_cast<std::size_t>(intensity_)];
      intensity = static_cast<float>(field.type == 'F' ? v[3] : v[3] / IntegerMax(field));
    }
    out.intensity.push_back(intensity);
    if (rgb_ >= 0) {
      const auto packed = static_cast<std::uint32_t>(v[4]);
      out.rgb.insert(out.rgb.end(),
                     {static_cast<std::uint8_t>(packed >> 16),
                      static_cast<std::uint8_t>(packed >> 8), static_cast<std::uint8_t>(packed)});
    }
    return Status::Ok();
  }

  Status ParseAscii(const RawChunk& chunk, PointBatch& out) const {
    std::vector<std::string_view> fields;
    return ForEachLine(
        chunk.bytes, chunk.first_line, [&](std::string_view line, std::uint64_t line_number) {
          auto error = [&](const std::string& problem) {
            return LineError(name_, line_number, problem);
          };
          SplitFields(line, 0, fields);
          if (fields.size() != tokens_)
            return error("a point line has " + std::to_string(tokens_) + " values, this one " +
                         std::to_string(fields.size()));
          double v[5] = {0, 0, 0, 0.5, 0};
          const int wanted[5] = {x_, y_, z_, intensity_, rgb_};
          for (int k = 0; k < 5; ++k) {
            if (wanted[k] < 0) continue;
            const PcdField& field = fields_[static_cast<std::size_t>(wanted[k])];
            const std::string_view token = fields[field.token];
            if (!ParseNumber(token, v[k])) return error(ShownText(token) + " is not a number");
            if (k == 4 && field.type == 'F') {
              // PCL prints a packed colour as the float whose bits hold 0x00RRGGBB.
              v[4] = std::bit_cast<std::uint32_t>(static_cast<float>(v[4]));
            } else if (k == 4 && !(v[4] >= 0 && v[4] <= 4294967295.0)) {
              return error("packed colour " + ShownText(token) + " is not a 32-bit value");
            }
          }
          if (Status s = Append(v, out); !s.ok()) return error(s.message());
          if (Status s = AsciiAttributes(fields, out); !s.ok()) return error(s.message());
          return Status::Ok();
        });
  }

  std::string path_, name_;
  PcdData data_;
  std::vector<PcdField> fields_;
  std::uint64_t data_offset_, header_lines_;
  std::size_t record_size_ = 0, tokens_ = 0;
  int x_ = -1, y_ = -1, z_ = -1, intensity_ = -1, rgb_ = -1;
  std::vector<int> attribute_fields_;  // fields kept as attributes, in order
  std::optional<RecordChunker> chunker_;
  std::shared_ptr<const std::vector<std::uint8_t>> unpacked_;
  std::uint64_t left_ = 0, next_index_ = 0;  // binary_compressed only
};

// What the header declares, as its lines come.
struct PcdHeader {
  std::vector<PcdField> fields;
  bool have_size = false, have_type = false;
  std::optional<double> width, height, points;
  std::optional<std::array<double, 7>> viewpoint;  // tx ty tz qw qx qy qz
  std::optional<PcdData> data;                     // the last line
};

bool IsCount(std::string_view token, double& value) {
  return ParseNumber(token, value) && value >= 0 && value == std::floor(value) && value < 4.3e9;
}

// SIZE, TYPE or COUNT (`key`): one entry per field.
bool ParseFieldLine(std::string_view key, const std::vector<std::string_view>& tokens,
                    PcdHeader& header, std::string& problem) {
  std::vector<PcdField>& fields = header.fields;
  if (fields.empty()) {
    problem = std::string(key) + " before FIELDS";
    return false;
  }
  if (tokens.size() != fields.size() + 1) {
    problem = std::string(key) + " has " + std::to_string(tokens.size() - 1) + " entries for " +
              std::to_string(fields.size()) + " FIELDS";
    return false;
  }
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const std::string_view t = tokens[i + 1];
    if (key == "SIZE") {
      if (t != "1" && t != "2" && t != "4" && t != "8") {
        problem = "SIZE " + ShownText(t) + " is not 1, 2, 4 or 8";
        return false;
      }
      fields[i].size = static_cast<std::size_t>(t[0] - '0');
    } else if (key == "TYPE") {
      if (t != "F" && t != "I" && t != "U") {
        problem = "TYPE " + ShownText(t) + " is not F, I or U";
        return false;
      }
      fields[i].type = t[0];
    } else {
      double value = 0;
      if (!IsCount(t, value) || value < 1 || value > 1e6) {
        problem = "COUNT " + ShownText(t) + " is not a positive integer";
        return false;
      }
      fields[i].count = static_cast<std::size_t>(value);
    }
  }
  header.have_size = header.have_size || key == "SIZE";
  header.have_type = header.have_type || key == "TYPE";
  return true;
}

// One header line (`tokens`, a key first) into `header`; what is wrong in `problem`.
bool ParseHeaderLine(const std::vector<std::string_view>& tokens, const std::string& line,
                     PcdHeader& header, std::string& problem) {
  const std::string_view key = tokens[0];
  auto fail = [&](std::string text) {
    problem = std::move(text);
    return false;
  };
  if (key == "VERSION") return true;
  if (key == "FIELDS") {
    if (tokens.size() < 2) return fail("FIELDS names no field");
    header.fields.clear();
    for (std::size_t i = 1; i < tokens.size(); ++i)
      header.fields.push_back({std::string(tokens[i])});
    return true;
  }
  if (key == "SIZE" || key == "TYPE" || key == "COUNT")
    return ParseFieldLine(key, tokens, header, problem);
  if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
    double value = 0;
    if (tokens.size() != 2 || !IsCount(tokens[1], value))
      return fail(std::string(key) + " needs one non-negative integer");
    (key == "WIDTH" ? header.width : key == "HEIGHT" ? header.height : header.points) = value;
    return true;
  }
  if (key == "VIEWPOINT") {
    std::array<double, 7> v{};
    if (tokens.size() != 8) return fail("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
    for (std::size_t i = 0; i < 7; ++i)
      if (!ParseNumber(tokens[i + 1], v[i]) || !std::isfinite(v[i]))
        return fail("VIEWPOINT value " + ShownText(tokens[i + 1]) + " is not a finite number");
    header.viewpoint = v;
    return true;
  }
  if (key != "DATA") return fail("unknown PCD header line '" + line.substr(0, 60) + "'");
  if (tokens.size() != 2) return fail("DATA needs ascii, binary or binary_compressed");
  if (tokens[1] == "ascii")
    header.data = PcdData::kAscii;
  else if (tokens[1] == "binary")
    header.data = PcdData::kBinary;
  else if (tokens[1] == "binary_compressed")
    header.data = PcdData::kCompressed;
  else
    return fail("DATA " + ShownText(tokens[1]) + " is not ascii, binary or binary_compressed");
  return true;
}

// The header, up to its DATA line (`lines` its number).
Result<PcdHeader> ReadPcdHeader(ByteSource& source, const std::string& name, std::uint64_t& lines) {
  PcdHeader header;
  std::string line, problem;
  std::vector<std::string_view> tokens;
  for (lines = 1; !header.data; ++lines) {
    ASBUILT_ASSIGN_OR_RETURN(bool have, source.ReadLine(line));
    if (!have) return LineError(name, lines, "file ends inside the PCD header (no DATA line)");
    SplitFields(line, 0, tokens);
    if (tokens.empty() || tokens[0].starts_with("#")) continue;
    if (!ParseHeaderLine(tokens, line, header, problem)) return LineError(name, lines, problem);
  }
  --lines;
  return header;
}

// Checks what the whole header says and lays out the fields (offsets in a record, first ascii
// token); the cloud's count and lattice into `out`.
Status LayOut(PcdHeader& header, const std::string& name, std::uint64_t line, CloudHeader& out) {
  if (header.fields.empty() || !header.have_size || !header.have_type)
    return LineError(name, line, "the PCD header lacks FIELDS, SIZE or TYPE before DATA");
  if (!header.width) return LineError(name, line, "the PCD header lacks WIDTH");
  const double width = *header.width, h = header.height.value_or(1);
  const double total = header.points.value_or(width * h);
  if (total != width * h)
    return LineError(
        name, line,
        "POINTS " + std::to_string(static_cast<std::uint64_t>(total)) +
            " is not WIDTH x HEIGHT = " + std::to_string(static_cast<std::uint64_t>(width)) +
            " x " + std::to_string(static_cast<std::uint64_t>(h)));
  std::size_t offset = 0, token = 0;
  for (PcdField& f : header.fields) {
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      return LineError(name, line,
                       "field '" + f.name + "' is a float of " + std::to_string(f.size) + " bytes");
    f.offset = offset;
    f.token = token;
    offset += f.size * f.count;
    token += f.count;
  }
  out.points = static_cast<std::uint64_t>(total);
  out.width = static_cast<std::uint32_t>(width);
  out.height = static_cast<std::uint32_t>(h);
  out.lattice = h > 1 ? Lattice::kRowMajor : Lattice::kNone;
  return Status::Ok();
}

}  // namespace

Result<std::unique_ptr<PointReader>> OpenPcdReader(const std::string& path, const std::string& name,
                                                   std::uint64_t memory_bytes) {
  ASBUILT_ASSIGN_OR_RETURN(ByteSource source, ByteSource::Open(path, name));
  std::uint64_t lines = 0;
  ASBUILT_ASSIGN_OR_RETURN(PcdHeader header, ReadPcdHeader(source, name, lines));
  CloudHeader cloud;
  ASBUILT_RETURN_IF_ERROR(LayOut(header, name, lines, cloud));
  auto reader = std::make_unique<PcdReader>(path, name, *header.data, std::move(header.fields),
                                            source.offset(), lines);
  if (reader->x() < 0 || reader->y() < 0 || reader->z() < 0)
    return LineError(name, lines, "the PCD FIELDS lack x, y or z");
  CloudHeader& out = reader->mutable_header();
  out.points = cloud.points;
  out.width = cloud.width;
  out.height = cloud.height;
  out.lattice = cloud.lattice;
  if (header.viewpoint) {
    const auto& v = *header.viewpoint;
    const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
    if (!(norm > 0)) return Status::BadInput(name + ": VIEWPOINT quaternion is zero");
    out.viewpoint =
        PoseFromQuaternion(v[3] / norm, v[4] / norm, v[5] / norm, v[6] / norm, {v[0], v[1], v[2]});
  }
  ASBUILT_RETURN_IF_ERROR(reader->OpenBody(memory_bytes));
  return std::unique_ptr<PointReader>(std::move(reader));
}

}  // namespace asbuilt
