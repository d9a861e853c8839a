#include "engine/formats/mesh_file_writer.hpp"

#include <bit>
#include <charconv>
#include <cstring>

namespace asbuilt {

static_assert(std::endian::native == std::endian::little, "binary PLY is written as host bytes");

Result<MeshFileFormat> ParseMeshFileFormat(std::string_view name) {
  std::string_view extension = name;
  if (const auto dot = name.rfind('.'); dot != std::string_view::npos)
    extension = name.substr(dot + 1);
  if (extension == "ply") return MeshFileFormat::kPly;
  if (extension == "obj") return MeshFileFormat::kObj;
  if (extension == "off") return MeshFileFormat::kOff;
  return Status::InvalidArgument("'" + std::string(name) +
                                 "' names no mesh format (ply, obj, off)");
}

MeshFileWriter::MeshFileWriter(OutputFile& out, MeshFileFormat format, std::string comment,
                               int decimals)
    : out_(out), format_(format), comment_(std::move(comment)), decimals_(decimals) {}

Status MeshFileWriter::Begin(std::uint64_t vertices, std::uint64_t triangles) {
  if (vertices > 0x7fffffffull)
    return Status::Unsupported("the mesh has " + std::to_string(vertices) +
                               " vertices; the formats store 31-bit indices");
  std::string head;
  const std::string v = std::to_string(vertices), f = std::to_string(triangles);
  if (format_ == MeshFileFormat::kPly) {
    head = "ply\nformat binary_little_endian 1.0\ncomment " + comment_ + "\nelement vertex " + v +
           "\nproperty double x\nproperty double y\nproperty double z\nproperty float "
           "intensity\nelement face " +
           f + "\nproperty list uchar int vertex_indices\nend_header\n";
  } else if (format_ == MeshFileFormat::kOff) {
    head = "OFF\n# " + comment_ + "\n" + v + " " + f + " 0\n";
  } else {
    head = "# " + comment_ + "\n# " + v + " vertices, " + f + " triangles\n";
  }
  return out_.Write(head);
}

Status MeshFileWriter::Vertex(const std::array<double, 3>& p, float intensity) {
  if (format_ == MeshFileFormat::kPly) {
    char record[28];
    std::memcpy(record, p.data(), 24);
    std::memcpy(record + 24, &intensity, 4);
    return out_.Write(record, sizeof(record));
  }
  char line[128];
  char* at = line;
  if (format_ == MeshFileFormat::kObj) {
    *at++ = 'v';
    *at++ = ' ';
  }
  for (int k = 0; k < 3; ++k) {
    at = std::to_chars(at, line + sizeof(line) - 2, p[k], std::chars_format::fixed, decimals_).ptr;
    *at++ = k < 2 ? ' ' : '\n';
  }
  return out_.Write(line, static_cast<std::size_t>(at - line));
}

Status MeshFileWriter::Face(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  if (format_ == MeshFileFormat::kPly) {
    char record[13];
    record[0] = 3;
    const std::int32_t index[3] = {static_cast<std::int32_t>(a), static_cast<std::int32_t>(b),
                                   static_cast<std::int32_t>(c)};
    std::memcpy(record + 1, index, 12);
    return out_.Write(record, sizeof(record));
  }
  const std::uint64_t base = format_ == MeshFileFormat::kObj ? 1 : 0;  // OBJ counts from 1
  char line[80];
  char* at = line;
  *at++ = format_ == MeshFileFormat::kObj ? 'f' : '3';
  for (const std::uint64_t i : {a, b, c}) {
    *at++ = ' ';
    at = std::to_chars(at, line + sizeof(line) - 2, i + base).ptr;
  }
  *at++ = '\n';
  return out_.Write(line, static_cast<std::size_t>(at - line));
}

}  // namespace asbuilt
