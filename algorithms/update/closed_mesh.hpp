// ClosedMesh: a plain indexed triangle mesh (double xyz vertices, index triples) for the solids
// and sectors of the solid update (seed 001 §4.1 "3D loading", §4.4): the model M^S, closed, and a
// scan's local mesh, open, in one type, with the measures the update checks — bounding box, area,
// signed volume and the count of unpaired edges that tells whether it bounds a volume.
//
// Owns: the value type, loading it from a mesh file (engine/formats/mesh_file_reader: OBJ, OFF,
// PLY, STL) or a STEP file (algorithms/model/solids ReadStepMesh: its solids tessellated), and
// its measures. "Closed" is a property a mesh has (UnpairedEdges() == 0), not one the type
// enforces: a sector is the same type with boundary edges.
// Thread-safety: value type; the functions are pure.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

struct ClosedMesh {
  std::vector<std::array<double, 3>> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside
};

struct MeshBox {
  std::array<double, 3> min{}, max{};  // both 0 for a mesh without vertices
};

// The box of the vertices.
MeshBox BoundingBox(const ClosedMesh& mesh);
// Σ of the triangles' areas, square metres.
double SurfaceArea(const ClosedMesh& mesh);
// Σ (a · (b × c)) / 6 over the triangles (divergence theorem): the enclosed volume of a closed mesh
// wound counter-clockwise seen from outside, positive; negative when it is wound inside out.
double SignedVolume(const ClosedMesh& mesh);
// Directed edges no triangle traverses the other way, plus edges used more than once in one
// direction: 0 for a closed, consistently oriented manifold (as solids/triangle_mesh.hpp counts).
std::uint64_t UnpairedEdges(const ClosedMesh& mesh);

struct ClosedMeshLoadOptions {
  double chordal_tolerance = 0.0005;  // STEP tessellation, metres
  double angular_tolerance = 0.5;     // radians
};

// What a load read, besides the mesh.
struct LoadedMesh {
  ClosedMesh mesh;
  std::string format;         // "step", "obj", "off", "ply", "stl"
  std::uint64_t solids = 0;   // STEP: the solids tessellated
  std::uint64_t dropped = 0;  // mesh files: degenerate triangles the reader dropped
};

// The mesh of `path`, by its extension: .step/.stp tessellated, else a mesh file. The errors of
// the readers (kNotFound, kBadInput naming the file and position); kInvalidArgument for an
// extension that names neither; kBadInput for a file without triangles.
Result<LoadedMesh> LoadClosedMesh(const std::string& path,
                                  const ClosedMeshLoadOptions& options = {});

}  // namespace asbuilt
