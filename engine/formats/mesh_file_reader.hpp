// ReadMeshFile: a triangle mesh file in — Wavefront OBJ, OFF, PLY (ascii, binary little- and
// big-endian) and STL (ascii, binary) — as vertices and triangles: the reader of what
// mesh_file_writer.hpp writes and of what other tools write (meshes and tessellated models that a
// scan is registered to, seed 001 §4.1's "3D loading").
//
// Owns: parsing the four formats. The format comes from the file's extension (.obj .off .ply .stl,
// as ParseMeshFileFormat reads it); STL is binary when its size is 84 + 50 × the count in its
// header, else ascii. Polygons are fanned into triangles (counted); triangles that repeat a vertex
// are dropped (counted); STL's corners, repeated per triangle, are welded where they are bitwise
// equal, so the mesh has shared vertices. Other elements — OBJ normals, texture coordinates,
// groups, materials, lines and points, PLY elements other than vertex and face, per-vertex
// properties other than x y z — are skipped, and what is not a face is counted. Errors are
// kBadInput and name the file, the line (text) or byte offset (binary) and what is wrong: a number
// that does not parse, an index past the vertices, a count the file does not hold, a face of
// fewer than 3 corners.
// Memory: the whole file is read at once (plus the mesh: 24 bytes a vertex, 12 a triangle).
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "engine/formats/mesh_file_writer.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct MeshFileData {
  std::vector<std::array<double, 3>> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // indices into vertices, file winding
  MeshFileFormat format = MeshFileFormat::kPly;
  bool binary = false;
  std::uint64_t polygons_fanned = 0;     // faces of more than 3 corners, split into triangles
  std::uint64_t degenerate_dropped = 0;  // triangles repeating a vertex index
  std::uint64_t elements_skipped = 0;    // OBJ lines and points, PLY elements that are not faces
  std::uint64_t duplicates_welded = 0;   // STL corners merged into an equal vertex
};

// The mesh in `path`. kNotFound when it cannot be opened; kInvalidArgument for an extension that
// names no mesh format; kBadInput for a malformed file.
Result<MeshFileData> ReadMeshFile(const std::string& path);

// The mesh in `data`, a file's bytes in `format`; `name` is how errors name the file.
Result<MeshFileData> ParseMeshFile(std::string_view data, MeshFileFormat format,
                                   const std::string& name);

}  // namespace asbuilt
