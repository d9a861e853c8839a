#include "engine/formats/mesh_file_writer.hpp"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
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
  if (extension == "stl") return MeshFileFormat::kStl;
  return Status::InvalidArgument("'" + std::string(name) +
                                 "' names no mesh format (ply, obj, off, stl)");
}

MeshFileWriter::MeshFileWriter(OutputFile& out, MeshFileFormat format, std::string comment,
                               int decimals)
    : out_(out), format_(format), comment_(std::move(comment)), decimals_(decimals) {}

Status MeshFileWriter::Begin(std::uint64_t vertices, std::uint64_t triangles) {
  if (vertices > 0x7fffffffull)
    return Status::Unsupported("the mesh has " + std::to_string(vertices) +
                               " vertices; the formats store 31-bit indices");
  if (format_ == MeshFileFormat::kStl) {
    if (triangles > 0xffffffffull)
      return Status::Unsupported("the mesh has " + std::to_string(triangles) +
                                 " triangles; STL counts them in 32 bits");
    // The header must not start with "solid" (readers would take the file for ASCII STL).
    char header[84] = {};
    const std::string text = "binary STL: " + comment_;
    std::memcpy(header, text.data(), std::min<std::size_t>(text.size(), 80));
    const auto count = static_cast<std::uint32_t>(triangles);
    std::memcpy(header + 80, &count, 4);
    stl_vertices_.clear();
    stl_vertices_.reserve(vertices);
    return out_.Write(header, sizeof(header));
  }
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
  if (format_ == MeshFileFormat::kStl) {
    stl_vertices_.push_back(
        {static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])});
    return Status::Ok();
  }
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

Status MeshFileWriter::StlFace(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  if (std::max({a, b, c}) >= stl_vertices_.size())
    return Status::InvalidArgument("STL face " + std::to_string(a) + " " + std::to_string(b) + " " +
                                   std::to_string(c) + " names a vertex not written yet");
  const std::array<float, 3>* corner[3] = {&stl_vertices_[a], &stl_vertices_[b], &stl_vertices_[c]};
  double u[3], v[3];
  for (int k = 0; k < 3; ++k) {
    u[k] = double{(*corner[1])[k]} - (*corner[0])[k];
    v[k] = double{(*corner[2])[k]} - (*corner[0])[k];
  }
  double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
  const double length = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
  float record[12] = {};
  for (int k = 0; k < 3; ++k)
    record[k] = length > 0 ? static_cast<float>(n[k] / length) : 0.0f;
  for (int i = 0; i < 3; ++i)
    std::memcpy(record + 3 + 3 * i, corner[i]->data(), 12);
  char bytes[50] = {};  // the trailing uint16 attribute count stays 0
  std::memcpy(bytes, record, sizeof(record));
  return out_.Write(bytes, sizeof(bytes));
}

Status MeshFileWriter::Face(std::uint64_t a, std::uint64_t b, std::uint64_t c) {
  if (format_ == MeshFileFormat::kStl) return StlFace(a, b, c);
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
