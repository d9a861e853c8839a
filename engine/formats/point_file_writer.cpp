#include "engine/formats/point_file_writer.hpp"

#include <algorithm>
#include <bit>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstring>

#include "engine/formats/e57_file_writer.hpp"
#include "engine/formats/las_file_writer.hpp"

namespace asbuilt {

static_assert(std::endian::native == std::endian::little,
              "binary PLY/PCD are written as host bytes");

Result<PointFileFormat> ParsePointFileFormat(std::string_view name) {
  std::string lower;
  for (char c : name)
    lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (lower == "ply" || lower.ends_with(".ply")) return PointFileFormat::kPly;
  if (lower == "xyz" || lower.ends_with(".xyz") || lower.ends_with(".txt"))
    return PointFileFormat::kXyz;
  if (lower == "pcd" || lower.ends_with(".pcd")) return PointFileFormat::kPcd;
  if (lower == "las" || lower.ends_with(".las")) return PointFileFormat::kLas;
  if (lower == "e57" || lower.ends_with(".e57")) return PointFileFormat::kE57;
  return Status::InvalidArgument("point format of '" + std::string(name) +
                                 "' is not ply, xyz, pcd, las or e57");
}

namespace {

const char* PlyType(ChannelType type) {
  switch (type) {
    case ChannelType::kInt8:
      return "char";
    case ChannelType::kUint8:
      return "uchar";
    case ChannelType::kInt16:
      return "short";
    case ChannelType::kUint16:
      return "ushort";
    case ChannelType::kInt32:
      return "int";
    case ChannelType::kUint32:
      return "uint";
    case ChannelType::kFloat32:
      return "float";
    default:  // float64, and the 64-bit integers PLY does not have
      return "double";
  }
}

// PCD TYPE letter of a channel type.
char PcdType(ChannelType type) {
  switch (type) {
    case ChannelType::kFloat32:
    case ChannelType::kFloat64:
      return 'F';
    case ChannelType::kInt8:
    case ChannelType::kInt16:
    case ChannelType::kInt32:
    case ChannelType::kInt64:
      return 'I';
    default:
      return 'U';
  }
}

// The PLY properties or PCD fields (names, sizes, types, counts) of the attributes.
std::string PlyAttributes(const std::vector<ScanAttribute>& attributes) {
  std::string out;
  for (const ScanAttribute& a : attributes)
    for (unsigned k = 0; k < a.components; ++k)
      out += std::string("property ") + PlyType(a.type) + " " + a.name +
             (a.components > 1 ? "_" + std::to_string(k) : "") + "\n";
  return out;
}

std::string PcdAttributes(const std::vector<ScanAttribute>& attributes, int part) {
  std::string out;
  for (const ScanAttribute& a : attributes) {
    out += ' ';
    if (part == 0) out += a.name;
    if (part == 1) out += std::to_string(ChannelTypeBytes(a.type));
    if (part == 2) out += PcdType(a.type);
    if (part == 3) out += std::to_string(a.components);
  }
  return out;
}

// Appends a packed attribute record as PLY wants it (64-bit integers as double).
void AppendPly(const std::vector<ScanAttribute>& attributes, const std::uint8_t* record,
               std::vector<std::uint8_t>& out) {
  for (const ScanAttribute& a : attributes) {
    const std::size_t bytes = ChannelTypeBytes(a.type);
    for (unsigned k = 0; k < a.components; ++k, record += bytes) {
      if (a.type != ChannelType::kInt64 && a.type != ChannelType::kUint64) {
        out.insert(out.end(), record, record + bytes);
        continue;
      }
      std::uint64_t raw;
      std::memcpy(&raw, record, 8);
      const double value = a.type == ChannelType::kInt64
                               ? static_cast<double>(static_cast<std::int64_t>(raw))
                               : static_cast<double>(raw);
      const auto* v = reinterpret_cast<const std::uint8_t*>(&value);
      out.insert(out.end(), v, v + 8);
    }
  }
}

void Append(std::vector<std::uint8_t>& out, const void* data, std::size_t bytes) {
  const auto* b = static_cast<const std::uint8_t*>(data);
  out.insert(out.end(), b, b + bytes);
}

std::string PlyHeader(const PointFields& f, std::uint64_t count) {
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment " + f.comment +
                       "\nelement vertex " + std::to_string(count) +
                       "\nproperty double x\nproperty double y\nproperty double z\nproperty "
                       "float intensity\n";
  if (f.colour) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (f.normals)
    header +=
        "property float nx\nproperty float ny\nproperty float nz\nproperty float confidence\n";
  header += PlyAttributes(f.attributes);
  if (f.label) header += "property uint " + f.label_name + "\n";
  return header + "end_header\n";
}

// One PCD header line per part (FIELDS, SIZE, TYPE, COUNT) over the fields in record order.
std::string PcdHeader(const PointFields& f, std::uint64_t count) {
  struct Field {
    std::string name;
    int size;
    char type;
  };
  const int xyz = f.pcd_double ? 8 : 4;
  std::vector<Field> fields = {
      {"x", xyz, 'F'}, {"y", xyz, 'F'}, {"z", xyz, 'F'}, {"intensity", 4, 'F'}};
  if (f.colour) fields.push_back({"rgb", 4, 'F'});
  if (f.normals)
    for (const char* n : {"normal_x", "normal_y", "normal_z", "confidence"})
      fields.push_back({n, 4, 'F'});
  std::string names = "FIELDS", sizes = "SIZE", types = "TYPE", counts = "COUNT";
  for (const Field& field : fields) {
    names += " " + field.name;
    sizes += " " + std::to_string(field.size);
    types += std::string(" ") + field.type;
    counts += " 1";
  }
  names += PcdAttributes(f.attributes, 0);
  sizes += PcdAttributes(f.attributes, 1);
  types += PcdAttributes(f.attributes, 2);
  counts += PcdAttributes(f.attributes, 3);
  if (f.label) {
    names += " " + f.label_name;
    sizes += " 4";
    types += " U";
    counts += " 1";
  }
  return "# .PCD v0.7 - " + f.comment + "\nVERSION 0.7\n" + names + "\n" + sizes + "\n" + types +
         "\n" + counts + "\nWIDTH " + std::to_string(count) +
         "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + std::to_string(count) + "\nDATA binary\n";
}

}  // namespace

namespace {

// LAS 1.4 table 24's data type of one value of `type` (1 u8 ... 10 double).
std::uint8_t LasDataType(ChannelType type) {
  switch (type) {
    case ChannelType::kUint8:
      return 1;
    case ChannelType::kInt8:
      return 2;
    case ChannelType::kUint16:
      return 3;
    case ChannelType::kInt16:
      return 4;
    case ChannelType::kUint32:
      return 5;
    case ChannelType::kInt32:
      return 6;
    case ChannelType::kUint64:
      return 7;
    case ChannelType::kInt64:
      return 8;
    case ChannelType::kFloat32:
      return 9;
    case ChannelType::kFloat64:
      return 10;
  }
  return 1;
}

// Appends `a` (at `offset` of the packed record) to the extra bytes: one field, an array of 2 or
// 3 (data types 11-30), or one field per component beyond that.
void AddExtra(const ScanAttribute& a, std::size_t offset, LasAttributeMap& map) {
  const auto bytes = static_cast<std::uint8_t>(ChannelTypeBytes(a.type));
  const std::uint8_t base = LasDataType(a.type);
  if (a.components <= 3) {
    map.extra.push_back({offset,
                         {a.name, static_cast<std::uint8_t>(base + 10 * (a.components - 1)),
                          static_cast<std::uint8_t>(bytes * a.components)}});
    return;
  }
  for (unsigned k = 0; k < a.components; ++k)
    map.extra.push_back({offset + k * bytes, {a.name + "_" + std::to_string(k), base, bytes}});
}

}  // namespace

E57Extra E57Extra::Of(const std::vector<ScanAttribute>& attributes) {
  E57Extra out;
  std::size_t at = 0;
  for (const ScanAttribute& a : attributes) {
    const bool integer = a.type == ChannelType::kUint8 || a.type == ChannelType::kUint16 ||
                         a.type == ChannelType::kUint32 || a.type == ChannelType::kInt32;
    const bool standard =
        a.name == "returnIndex" || a.name == "returnCount" || a.name == "isTimeStampInvalid";
    if (a.components == 1 && standard && integer) {
      const std::int64_t max = a.type == ChannelType::kUint8    ? 0xFF
                               : a.type == ChannelType::kUint16 ? 0xFFFF
                               : a.type == ChannelType::kUint32 ? 0xFFFFFFFFll
                                                                : 0x7FFFFFFFll;
      out.fields.push_back({a.name, false, a.type == ChannelType::kInt32 ? -max - 1 : 0, max});
      out.at.push_back({at, a.type});
    }
    if (a.components == 1 && a.name == "timeStamp" && a.type == ChannelType::kFloat64) {
      out.fields.push_back({a.name, true, 0, 0});
      out.at.push_back({at, a.type});
    }
    at += ChannelTypeBytes(a.type) * a.components;
  }
  return out;
}

void E57Extra::Values(const std::uint8_t* record, std::vector<std::int64_t>& out) const {
  out.clear();
  for (const auto& [offset, type] : at) {
    const std::uint8_t* v = record + offset;
    std::int64_t value = 0;
    if (type == ChannelType::kUint8) value = v[0];
    if (type == ChannelType::kUint16) value = v[0] | (v[1] << 8);
    if (type == ChannelType::kUint32) {
      std::uint32_t u;
      std::memcpy(&u, v, 4);
      value = u;
    }
    if (type == ChannelType::kInt32) {
      std::int32_t i;
      std::memcpy(&i, v, 4);
      value = i;
    }
    if (type == ChannelType::kFloat64) std::memcpy(&value, v, 8);
    out.push_back(value);
  }
}

LasAttributeMap LasAttributeMap::Of(const std::vector<ScanAttribute>& attributes) {
  LasAttributeMap map;
  std::size_t at = 0;
  for (const ScanAttribute& a : attributes) {
    const auto offset = static_cast<int>(at);
    const bool one = a.components == 1;
    bool taken = false;
    const auto is = [&](const char* name, ChannelType type) {
      const bool match = one && a.name == name && a.type == type;
      taken = taken || match;
      return match;
    };
    if (is("return_number", ChannelType::kUint8)) map.return_number = offset;
    if (is("number_of_returns", ChannelType::kUint8)) map.number_of_returns = offset;
    if (is("classification", ChannelType::kUint8)) map.classification = offset;
    if (is("classification_flags", ChannelType::kUint8)) map.flags = offset;
    if (is("scanner_channel", ChannelType::kUint8)) map.scanner_channel = offset;
    if (is("scan_direction", ChannelType::kUint8)) map.scan_direction = offset;
    if (is("edge_of_flight_line", ChannelType::kUint8)) map.edge = offset;
    if (is("user_data", ChannelType::kUint8)) map.user_data = offset;
    if (is("scan_angle", ChannelType::kInt16)) map.scan_angle = offset;
    if (is("scan_angle_rank", ChannelType::kInt8)) map.scan_angle_rank = offset;
    if (is("point_source_id", ChannelType::kUint16)) map.point_source_id = offset;
    if (is("gps_time", ChannelType::kFloat64)) map.gps_time = offset;
    if (!taken) AddExtra(a, at, map);
    at += ChannelTypeBytes(a.type) * a.components;
  }
  return map;
}

void LasAttributeMap::ExtraBytesOf(const std::uint8_t* record,
                                   std::vector<std::uint8_t>& out) const {
  out.clear();
  for (const Extra& e : extra)
    out.insert(out.end(), record + e.offset, record + e.offset + e.field.bytes);
}

void LasAttributeMap::Fill(const std::uint8_t* record, LasPoint& p) const {
  const auto u8 = [&](int at, std::uint8_t& to) {
    if (at >= 0) to = record[at];
  };
  u8(return_number, p.return_number);
  u8(number_of_returns, p.number_of_returns);
  u8(classification, p.classification);
  u8(flags, p.classification_flags);
  u8(scanner_channel, p.scanner_channel);
  u8(scan_direction, p.scan_direction);
  u8(edge, p.edge_of_flight_line);
  u8(user_data, p.user_data);
  if (scan_angle >= 0) std::memcpy(&p.scan_angle, record + scan_angle, 2);
  if (scan_angle < 0 && scan_angle_rank >= 0)  // degrees to units of 0.006°
    p.scan_angle = static_cast<std::int16_t>(
        std::lround(static_cast<std::int8_t>(record[scan_angle_rank]) / 0.006));
  if (point_source_id >= 0) std::memcpy(&p.point_source_id, record + point_source_id, 2);
  if (gps_time >= 0) std::memcpy(&p.gps_time, record + gps_time, 8);
}

PointFileWriter::PointFileWriter(OutputFile& out, PointFileFormat format, PointFields fields)
    : out_(out), format_(format), fields_(std::move(fields)) {
  for (const ScanAttribute& a : fields_.attributes)
    attribute_bytes_ += ChannelTypeBytes(a.type) * a.components;
  las_map_ = LasAttributeMap::Of(fields_.attributes);
}

PointFileWriter::~PointFileWriter() = default;

Status PointFileWriter::Header(std::uint64_t count) {
  if ((format_ == PointFileFormat::kLas || format_ == PointFileFormat::kE57) && fields_.normals)
    return Status::InvalidArgument(out_.path() +
                                   ": LAS and E57 hold no normals; write them as ply, pcd or xyz");
  if (format_ == PointFileFormat::kE57 && fields_.label)
    return Status::InvalidArgument(
        out_.path() + ": E57 has no field for a label; write labels as ply, pcd, xyz or las");
  if (format_ == PointFileFormat::kLas) {
    LasFields las;
    las.colour = fields_.colour;
    for (const LasAttributeMap::Extra& e : las_map_.extra)
      las.extra_bytes.push_back(e.field);
    if (fields_.label) las.extra_bytes.push_back({fields_.label_name, 5, 4});  // uint32
    las.quantum = fields_.quantum;
    las.bounds = fields_.bounds;
    las_ = std::make_unique<LasFileWriter>(out_, las);
    return las_->Begin();
  }
  if (format_ == PointFileFormat::kE57) {
    e57_ = std::make_unique<E57FileWriter>(out_);
    e57_extra_ = E57Extra::Of(fields_.attributes);
    ASBUILT_RETURN_IF_ERROR(e57_->Begin());
    return e57_->BeginScan({.name = fields_.name,
                            .guid = {},
                            .description = fields_.comment,
                            .pose = fields_.pose,
                            .quantum = fields_.quantum,
                            .bounds = fields_.bounds,
                            .colour = fields_.colour,
                            .rows = fields_.rows,
                            .columns = fields_.columns,
                            .extra = e57_extra_.fields});
  }
  std::string header;
  if (format_ == PointFileFormat::kPly) header = PlyHeader(fields_, count);
  if (format_ == PointFileFormat::kPcd) header = PcdHeader(fields_, count);
  return out_.Write(header);
}

Status PointFileWriter::Finish() {
  if (las_) return las_->Finish();
  if (e57_) {
    ASBUILT_RETURN_IF_ERROR(e57_->EndScan());
    return e57_->Finish();
  }
  return Status::Ok();
}

Status PointFileWriter::XyzLine(const double position[3], float intensity, const std::uint8_t* rgb,
                                const float* normal, std::uint32_t label) {
  // At most 3 coordinates and 4 normal values of ~30 characters, 3 colours and a label: the
  // bound checks only keep the compiler's overflow analysis satisfied.
  char line[320];
  char* at = line;
  char* const end = line + sizeof line;
  const auto put = [&](char c) {
    if (at < end) *at++ = c;
  };
  for (int i = 0; i < 3; ++i) {
    at = std::to_chars(at, end, position[i], std::chars_format::fixed, fields_.decimals).ptr;
    put(' ');
  }
  at = std::to_chars(at, end, intensity, std::chars_format::fixed, 6).ptr;
  for (int i = 0; fields_.colour && i < 3; ++i) {
    put(' ');
    at = std::to_chars(at, end, unsigned{rgb[i]}).ptr;
  }
  for (int i = 0; fields_.normals && i < 4; ++i) {
    put(' ');
    at = std::to_chars(at, end, normal[i], std::chars_format::fixed, 6).ptr;
  }
  if (fields_.label) {
    put(' ');
    at = std::to_chars(at, end, label).ptr;
  }
  if (at == end) return Status::Internal(out_.path() + ": an XYZ line longer than 320 bytes");
  put('\n');
  return out_.Write(line, static_cast<std::size_t>(at - line));
}

Status PointFileWriter::Point(const double position[3], float intensity, const std::uint8_t* rgb,
                              const float* normal, std::uint32_t row, std::uint32_t column,
                              const std::uint8_t* attributes, std::uint32_t label) {
  const auto level =
      static_cast<std::uint16_t>(std::lround(std::clamp(intensity, 0.0f, 1.0f) * 65535.0f));
  if (las_) {
    LasPoint p;
    std::copy(position, position + 3, p.position);
    p.intensity = level;
    for (int k = 0; fields_.colour && k < 3; ++k)
      p.rgb[static_cast<std::size_t>(k)] = static_cast<std::uint16_t>(rgb[k] * 257);
    record_.clear();
    if (attribute_bytes_) {
      las_map_.Fill(attributes, p);
      las_map_.ExtraBytesOf(attributes, record_);
    }
    if (fields_.label) Append(record_, &label, 4);
    return las_->Point(p, record_.empty() ? nullptr : record_.data());
  }
  if (e57_) {
    E57Point p;
    std::copy(position, position + 3, p.position);
    p.intensity = level;
    if (fields_.colour) std::copy(rgb, rgb + 3, p.rgb.begin());
    p.row = row;
    p.column = column;
    if (!e57_extra_.fields.empty()) {
      e57_extra_.Values(attributes, e57_values_);
      p.extra = e57_values_.data();
    }
    return e57_->Point(p);
  }
  if (format_ == PointFileFormat::kXyz) return XyzLine(position, intensity, rgb, normal, label);
  record_.clear();
  if (format_ == PointFileFormat::kPly || fields_.pcd_double) {
    Append(record_, position, 24);
  } else {
    for (int k = 0; k < 3; ++k) {
      const auto f = static_cast<float>(position[k]);
      float32_error_ = std::max(float32_error_, std::abs(position[k] - double{f}));
      Append(record_, &f, 4);
    }
  }
  Append(record_, &intensity, 4);
  if (fields_.colour && format_ == PointFileFormat::kPly) Append(record_, rgb, 3);
  if (fields_.colour && format_ == PointFileFormat::kPcd) {
    // PCL's packing: the bits 0x00RRGGBB read as the float `rgb` (PointXYZRGB).
    const std::uint32_t packed =
        (std::uint32_t{rgb[0]} << 16) | (std::uint32_t{rgb[1]} << 8) | rgb[2];
    Append(record_, &packed, 4);
  }
  if (fields_.normals) Append(record_, normal, 16);
  if (attribute_bytes_) {
    if (format_ == PointFileFormat::kPly)
      AppendPly(fields_.attributes, attributes, record_);
    else
      Append(record_, attributes, attribute_bytes_);
  }
  if (fields_.label) Append(record_, &label, 4);
  return out_.Write(record_.data(), record_.size());
}

}  // namespace asbuilt
