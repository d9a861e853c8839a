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

PointFileWriter::PointFileWriter(OutputFile& out, PointFileFormat format, PointFields fields)
    : out_(out), format_(format), fields_(std::move(fields)) {}

PointFileWriter::~PointFileWriter() = default;

Status PointFileWriter::Header(std::uint64_t count) {
  if ((format_ == PointFileFormat::kLas || format_ == PointFileFormat::kE57) && fields_.normals)
    return Status::InvalidArgument(out_.path() +
                                   ": LAS and E57 hold no normals; write them as ply, pcd or xyz");
  if (format_ == PointFileFormat::kLas) {
    LasFields las;
    las.colour = fields_.colour;
    las.quantum = fields_.quantum;
    las.bounds = fields_.bounds;
    las_ = std::make_unique<LasFileWriter>(out_, las);
    return las_->Begin();
  }
  if (format_ == PointFileFormat::kE57) {
    e57_ = std::make_unique<E57FileWriter>(out_);
    ASBUILT_RETURN_IF_ERROR(e57_->Begin());
    return e57_->BeginScan({.name = fields_.name,
                            .guid = {},
                            .description = fields_.comment,
                            .pose = fields_.pose,
                            .quantum = fields_.quantum,
                            .bounds = fields_.bounds,
                            .colour = fields_.colour,
                            .rows = fields_.rows,
                            .columns = fields_.columns});
  }
  const bool colour = fields_.colour, normals = fields_.normals;
  std::string header;
  if (format_ == PointFileFormat::kPly) {
    header = "ply\nformat binary_little_endian 1.0\ncomment " + fields_.comment +
             "\nelement vertex " + std::to_string(count) +
             "\nproperty double x\nproperty double y\nproperty double z\nproperty float "
             "intensity\n";
    if (colour) header += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    if (normals)
      header +=
          "property float nx\nproperty float ny\nproperty float nz\nproperty float "
          "confidence\n";
    header += "end_header\n";
  } else if (format_ == PointFileFormat::kPcd) {
    header = "# .PCD v0.7 - " + fields_.comment + "\nVERSION 0.7\nFIELDS x y z intensity" +
             (colour ? " rgb" : "") + (normals ? " normal_x normal_y normal_z confidence" : "") +
             "\nSIZE 8 8 8 4" + (colour ? " 4" : "") + (normals ? " 4 4 4 4" : "") +
             "\nTYPE F F F F" + (colour ? " U" : "") + (normals ? " F F F F" : "") +
             "\nCOUNT 1 1 1 1" + (colour ? " 1" : "") + (normals ? " 1 1 1 1" : "") + "\nWIDTH " +
             std::to_string(count) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
             std::to_string(count) + "\nDATA binary\n";
  }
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

Status PointFileWriter::Point(const double position[3], float intensity, const std::uint8_t* rgb,
                              const float* normal, std::uint32_t row, std::uint32_t column) {
  const auto level =
      static_cast<std::uint16_t>(std::lround(std::clamp(intensity, 0.0f, 1.0f) * 65535.0f));
  if (las_) {
    LasPoint p;
    std::copy(position, position + 3, p.position);
    p.intensity = level;
    for (int k = 0; fields_.colour && k < 3; ++k)
      p.rgb[static_cast<std::size_t>(k)] = static_cast<std::uint16_t>(rgb[k] * 257);
    return las_->Point(p);
  }
  if (e57_) {
    E57Point p;
    std::copy(position, position + 3, p.position);
    p.intensity = level;
    if (fields_.colour) std::copy(rgb, rgb + 3, p.rgb.begin());
    p.row = row;
    p.column = column;
    return e57_->Point(p);
  }
  if (format_ == PointFileFormat::kXyz) {
    char line[240];
    char* at = line;
    for (int i = 0; i < 3; ++i) {
      at = std::to_chars(at, line + sizeof line, position[i], std::chars_format::fixed,
                         fields_.decimals)
               .ptr;
      *at++ = ' ';
    }
    at = std::to_chars(at, line + sizeof line, intensity, std::chars_format::fixed, 6).ptr;
    for (int i = 0; fields_.normals && i < 4; ++i) {
      *at++ = ' ';
      at = std::to_chars(at, line + sizeof line, normal[i], std::chars_format::fixed, 6).ptr;
    }
    *at++ = '\n';
    return out_.Write(line, static_cast<std::size_t>(at - line));
  }
  std::uint8_t record[52];
  std::memcpy(record, position, 24);
  std::memcpy(record + 24, &intensity, 4);
  std::size_t size = 28;
  if (fields_.colour) {
    if (format_ == PointFileFormat::kPly) {
      std::memcpy(record + 28, rgb, 3);
      size = 31;
    } else {
      const std::uint32_t packed =
          (std::uint32_t{rgb[0]} << 16) | (std::uint32_t{rgb[1]} << 8) | rgb[2];
      std::memcpy(record + 28, &packed, 4);
      size = 32;
    }
  }
  if (fields_.normals) {
    std::memcpy(record + size, normal, 16);
    size += 16;
  }
  return out_.Write(record, size);
}

}  // namespace asbuilt
