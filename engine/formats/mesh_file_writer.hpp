// MeshFileWriter: a triangle mesh out as PLY, OBJ, OFF or STL — the one writer of each mesh
// format, shared by `export-mesh`, `query mesh` and the model's mesh exports.
//
// Owns the formats' layouts: binary little-endian PLY (double x y z, float intensity; faces as
// uchar 3 + int32 indices), Wavefront OBJ text (`v x y z`, `f a b c` counting from 1) and OFF text
// (counts line, `x y z`, `3 a b c`), text coordinates with `decimals` decimals, and binary STL
// (80-byte header, uint32 count, per triangle a float32 normal, 3 float32 corners and a zero
// uint16; STL repeats the corners in every triangle, so the writer keeps the vertices, 12 bytes
// each, until the faces are written). Indices are 31-bit in every format. Thread-safety: one thread
// at a time (it writes to one OutputFile).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/formats/output_file.hpp"

namespace asbuilt {

enum class MeshFileFormat { kPly, kObj, kOff, kStl };

// "ply" | "obj" | "off" | "stl", or from an output file's extension; kInvalidArgument otherwise.
Result<MeshFileFormat> ParseMeshFileFormat(std::string_view name);

class MeshFileWriter {
 public:
  // REQUIRES: `out` outlives the writer.
  MeshFileWriter(OutputFile& out, MeshFileFormat format, std::string comment, int decimals);

  // The header of `vertices` vertices and `triangles` triangles; kUnsupported beyond 31-bit
  // indices (and, for STL, beyond 32-bit triangle counts). REQUIRES: called once, then exactly
  // `vertices` Vertex and `triangles` Face calls.
  Status Begin(std::uint64_t vertices, std::uint64_t triangles);
  Status Vertex(const std::array<double, 3>& position, float intensity);
  // Vertex numbers from 0 in the order of the Vertex calls.
  Status Face(std::uint64_t a, std::uint64_t b, std::uint64_t c);

 private:
  Status StlFace(std::uint64_t a, std::uint64_t b, std::uint64_t c);

  OutputFile& out_;
  MeshFileFormat format_;
  std::string comment_;
  int decimals_;
  std::vector<std::array<float, 3>> stl_vertices_;  // STL only
};

}  // namespace asbuilt
