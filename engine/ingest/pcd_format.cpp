#include "engine/ingest/pcd_format.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "engine/ingest/byte_source.hpp"
#include "engine/ingest/lzf.hpp"
#include "engine/ingest/text_numbers.hpp"
#include "engine/ingest/text_source.hpp"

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
    if (data_ == PcdData::kAscii) {
      ASBUILT_ASSIGN_OR_RETURN(TextSource text, TextSource::Open(path_));
      text_ = std::make_unique<TextSource>(std::move(text));
      return Rewind();
    }
    ASBUILT_ASSIGN_OR_RETURN(ByteSource bytes, ByteSource::Open(path_, name_));
    bytes_ = std::make_unique<ByteSource>(std::move(bytes));
    ASBUILT_RETURN_IF_ERROR(bytes_->Seek(data_offset_));
    const double needed = static_cast<double>(header_.points) * static_cast<double>(record_size_);
    auto where = [&](std::uint64_t at) { return name_ + ": byte " + std::to_string(at) + ": "; };
    if (data_ == PcdData::kBinary) {
      const auto available = static_cast<double>(bytes_->remaining());
      if (needed != available)
        return Status::BadInput(where(data_offset_) + "POINTS " + std::to_string(header_.points) +
                                " of " + std::to_string(record_size_) + " bytes need " +
                                std::to_string(static_cast<std::uint64_t>(needed)) +
                                " bytes of binary data, the file " +
                                (needed > available ? "has only " : "has ") +
                                std::to_string(bytes_->remaining()));
      return Rewind();
    }
    std::string sizes;
    ASBUILT_RETURN_IF_ERROR(bytes_->Read(8, sizes, "the binary_compressed sizes"));
    std::uint32_t compressed = 0, uncompressed = 0;
    std::memcpy(&compressed, sizes.data(), 4);
    std::memcpy(&uncompressed, sizes.data() + 4, 4);
    if (static_cast<double>(uncompressed) != needed)
      return Status::BadInput(where(data_offset_ + 4) + "uncompressed size " +
                              std::to_string(uncompressed) + " is not POINTS " +
                              std::to_string(header_.points) + " x " +
                              std::to_string(record_size_) + " bytes");
    if (compressed > bytes_->remaining())
      return Status::BadInput(where(data_offset_) + "compressed size " +
                              std::to_string(compressed) + " exceeds the " +
                              std::to_string(bytes_->remaining()) + " bytes that follow");
    if (std::uint64_t{compressed} + uncompressed > memory_bytes)
      return Status::InvalidArgument(
          name_ + ": binary_compressed data needs " +
          std::to_string((std::uint64_t{compressed} + uncompressed) >> 20) +
          " MiB to decompress, more than the memory budget allows; raise --memory");
    std::string packed;
    ASBUILT_RETURN_IF_ERROR(bytes_->Read(compressed, packed, "the compressed data"));
    auto unpacked = std::make_shared<std::vector<std::uint8_t>>(uncompressed);
    const std::string problem = LzfDecompress(
        {reinterpret_cast<const std::uint8_t*>(packed.data()), packed.size()}, *unpacked);
    if (!problem.empty()) return Status::BadInput(where(data_offset_ + 8) + problem);
    unpacked_ = std::move(unpacked);
    return Rewind();
  }

  std::uint64_t resident_bytes() const override { return unpacked_ ? unpacked_->size() : 0; }

  Status Rewind() override {
    left_ = header_.points;
    next_index_ = 0;
    if (text_) return text_->Seek(data_offset_, header_lines_);
    if (data_ == PcdData::kBinary) return bytes_->Seek(data_offset_);
    return Status::Ok();
  }

  std::uint64_t data_bytes() const override {
    return (text_ ? text_->size_bytes() : bytes_->size()) - data_offset_;
  }

  Result<bool> ReadChunk(RawChunk& chunk, std::size_t max_bytes) override {
    chunk.first_index = next_index_;
    if (left_ == 0) {
      if (text_) {
        ASBUILT_ASSIGN_OR_RETURN(bool at_end, text_->AtEndIgnoringBlankLines());
        if (!at_end)
          return Status::BadInput(name_ + ": line " + std::to_string(text_->line_number()) +
                                  ": more points than POINTS " + std::to_string(header_.points));
      }
      return false;
    }
    if (text_) {
      chunk.first_line = text_->line_number();
      chunk.first_offset = text_->offset();
      ASBUILT_ASSIGN_OR_RETURN(chunk.count, text_->TakeLines(left_, max_bytes, chunk.bytes));
      if (chunk.count == 0)
        return Status::BadInput(name_ + ": line " + std::to_string(text_->line_number()) +
                                ": file ends after " + std::to_string(header_.points - left_) +
                                " of the " + std::to_string(header_.points) +
                                " points that POINTS declares");
      chunk.end_offset = text_->offset();
    } else {
      chunk.count =
          std::min<std::uint64_t>(left_, std::max<std::size_t>(1, max_bytes / record_size_));
      if (data_ == PcdData::kBinary) {
        chunk.first_offset = bytes_->offset();
        ASBUILT_RETURN_IF_ERROR(bytes_->Read(static_cast<std::size_t>(chunk.count) * record_size_,
                                             chunk.bytes, "the point data"));
        chunk.end_offset = bytes_->offset();
      } else {
        chunk.first_offset = chunk.end_offset =
            data_offset_ + (bytes_->size() - data_offset_) * (next_index_ + chunk.count) /
                               std::max<std::uint64_t>(1, header_.points);
      }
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
    out.valid.reserve(n);
    if (header_.has_colour) out.rgb.reserve(3 * n);
    if (text_) return ParseAscii(chunk, out);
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
    std::string_view text = chunk.bytes;
    std::uint64_t line_number = chunk.first_line;
    for (std::size_t pos = 0; pos < text.size(); ++line_number) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string_view::npos) end = text.size();
      const std::string_view line = text.substr(pos, end - pos);
      pos = end + 1;
      auto error = [&](const std::string& problem) {
        return Status::BadInput(name_ + ": line " + std::to_string(line_number) + ": " + problem);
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
        if (!ParseNumber(token, v[k])) return error("'" + std::string(token) + "' is not a number");
        if (k == 4 && field.type == 'F') {
          // PCL prints a packed colour as the float whose bits hold 0x00RRGGBB.
          v[4] = std::bit_cast<std::uint32_t>(static_cast<float>(v[4]));
        } else if (k == 4 && !(v[4] >= 0 && v[4] <= 4294967295.0)) {
          return error("packed colour '" + std::string(token) + "' is not a 32-bit value");
        }
      }
      if (Status s = Append(v, out); !s.ok()) return error(s.message());
    }
    return Status::Ok();
  }

  std::string path_, name_;
  PcdData data_;
  std::vector<PcdField> fields_;
  std::uint64_t data_offset_, header_lines_;
  std::size_t record_size_ = 0, tokens_ = 0;
  int x_ = -1, y_ = -1, z_ = -1, intensity_ = -1, rgb_ = -1;
  std::unique_ptr<TextSource> text_;
  std::unique_ptr<ByteSource> bytes_;
  std::shared_ptr<const std::vector<std::uint8_t>> unpacked_;
  std::uint64_t left_ = 0, next_index_ = 0;
};

}  // namespace

Result<std::unique_ptr<PointReader>> OpenPcdReader(const std::string& path, const std::string& name,
                                                   std::uint64_t memory_bytes) {
  ASBUILT_ASSIGN_OR_RETURN(ByteSource header, ByteSource::Open(path, name));
  std::string line;
  std::uint64_t number = 0;
  auto error = [&](const std::string& problem) {
    return Status::BadInput(name + ": line " + std::to_string(number) + ": " + problem);
  };
  std::vector<std::string_view> tokens;
  std::vector<PcdField> fields;
  bool have_size = false, have_type = false;
  std::optional<double> width, height, points;
  std::optional<std::array<double, 7>> viewpoint;
  std::optional<PcdData> data;
  auto count_of = [&](std::string_view what) -> Status {
    if (fields.empty()) return error(std::string(what) + " before FIELDS");
    if (tokens.size() != fields.size() + 1)
      return error(std::string(what) + " has " + std::to_string(tokens.size() - 1) +
                   " entries for " + std::to_string(fields.size()) + " FIELDS");
    return Status::Ok();
  };
  auto integer = [&](std::string_view token, double& value) {
    return ParseNumber(token, value) && value >= 0 && value == std::floor(value) && value < 4.3e9;
  };
  while (!data) {
    ++number;
    ASBUILT_ASSIGN_OR_RETURN(bool have, header.ReadLine(line));
    if (!have) return error("file ends inside the PCD header (no DATA line)");
    SplitFields(line, 0, tokens);
    if (tokens.empty() || tokens[0].starts_with("#")) continue;
    const std::string_view key = tokens[0];
    if (key == "VERSION") continue;
    if (key == "FIELDS") {
      if (tokens.size() < 2) return error("FIELDS names no field");
      fields.clear();
      for (std::size_t i = 1; i < tokens.size(); ++i)
        fields.push_back({std::string(tokens[i])});
    } else if (key == "SIZE") {
      ASBUILT_RETURN_IF_ERROR(count_of("SIZE"));
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::string_view t = tokens[i + 1];
        if (t != "1" && t != "2" && t != "4" && t != "8")
          return error("SIZE '" + std::string(t) + "' is not 1, 2, 4 or 8");
        fields[i].size = static_cast<std::size_t>(t[0] - '0');
      }
      have_size = true;
    } else if (key == "TYPE") {
      ASBUILT_RETURN_IF_ERROR(count_of("TYPE"));
      for (std::size_t i = 0; i < fields.size(); ++i) {
        const std::string_view t = tokens[i + 1];
        if (t != "F" && t != "I" && t != "U")
          return error("TYPE '" + std::string(t) + "' is not F, I or U");
        fields[i].type = t[0];
      }
      have_type = true;
    } else if (key == "COUNT") {
      ASBUILT_RETURN_IF_ERROR(count_of("COUNT"));
      for (std::size_t i = 0; i < fields.size(); ++i) {
        double value = 0;
        if (!integer(tokens[i + 1], value) || value < 1 || value > 1e6)
          return error("COUNT '" + std::string(tokens[i + 1]) + "' is not a positive integer");
        fields[i].count = static_cast<std::size_t>(value);
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      double value = 0;
      if (tokens.size() != 2 || !integer(tokens[1], value))
        return error(std::string(key) + " needs one non-negative integer");
      (key == "WIDTH" ? width : key == "HEIGHT" ? height : points) = value;
    } else if (key == "VIEWPOINT") {
      std::array<double, 7> v{};
      if (tokens.size() != 8) return error("VIEWPOINT needs 7 numbers (tx ty tz qw qx qy qz)");
      for (int i = 0; i < 7; ++i)
        if (!ParseNumber(tokens[static_cast<std::size_t>(i) + 1], v[static_cast<std::size_t>(i)]) ||
            !std::isfinite(v[static_cast<std::size_t>(i)]))
          return error("VIEWPOINT value '" + std::string(tokens[static_cast<std::size_t>(i) + 1]) +
                       "' is not a finite number");
      viewpoint = v;
    } else if (key == "DATA") {
      if (tokens.size() != 2) return error("DATA needs ascii, binary or binary_compressed");
      if (tokens[1] == "ascii")
        data = PcdData::kAscii;
      else if (tokens[1] == "binary")
        data = PcdData::kBinary;
      else if (tokens[1] == "binary_compressed")
        data = PcdData::kCompressed;
      else
        return error("DATA '" + std::string(tokens[1]) +
                     "' is not ascii, binary or binary_compressed");
    } else {
      return error("unknown PCD header line '" + line.substr(0, 60) + "'");
    }
  }
  if (fields.empty() || !have_size || !have_type)
    return error("the PCD header lacks FIELDS, SIZE or TYPE before DATA");
  if (!width) return error("the PCD header lacks WIDTH");
  const double h = height.value_or(1);
  const double total = points.value_or(*width * h);
  if (total != *width * h)
    return error("POINTS " + std::to_string(static_cast<std::uint64_t>(total)) +
                 " is not WIDTH x HEIGHT = " + std::to_string(static_cast<std::uint64_t>(*width)) +
                 " x " + std::to_string(static_cast<std::uint64_t>(h)));
  std::size_t offset = 0, token = 0;
  for (PcdField& f : fields) {
    if (f.type == 'F' && f.size != 4 && f.size != 8)
      return error("field '" + f.name + "' is a float of " + std::to_string(f.size) + " bytes");
    f.offset = offset;
    f.token = token;
    offset += f.size * f.count;
    token += f.count;
  }
  auto reader =
      std::make_unique<PcdReader>(path, name, *data, std::move(fields), header.offset(), number);
  if (reader->x() < 0 || reader->y() < 0 || reader->z() < 0)
    return error("the PCD FIELDS lack x, y or z");
  CloudHeader& out = reader->mutable_header();
  out.points = static_cast<std::uint64_t>(total);
  out.width = static_cast<std::uint32_t>(*width);
  out.height = static_cast<std::uint32_t>(h);
  out.organized = h > 1;
  if (viewpoint) {
    const auto& v = *viewpoint;
    const double norm = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5] + v[6] * v[6]);
    if (!(norm > 0)) return Status::BadInput(name + ": VIEWPOINT quaternion is zero");
    const double w = v[3] / norm, x = v[4] / norm, y = v[5] / norm, z = v[6] / norm;
    out.viewpoint = std::array<double, 16>{1 - 2 * (y * y + z * z),
                                           2 * (x * y - z * w),
                                           2 * (x * z + y * w),
                                           v[0],
                                           2 * (x * y + z * w),
                                           1 - 2 * (x * x + z * z),
                                           2 * (y * z - x * w),
                                           v[1],
                                           2 * (x * z - y * w),
                                           2 * (y * z + x * w),
                                           1 - 2 * (x * x + y * y),
                                           v[2],
                                           0,
                                           0,
                                           0,
                                           1};
  }
  ASBUILT_RETURN_IF_ERROR(reader->OpenBody(memory_bytes));
  return std::unique_ptr<PointReader>(std::move(reader));
}

}  // namespace asbuilt
