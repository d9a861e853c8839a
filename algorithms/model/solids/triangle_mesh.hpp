// TriangleMesh: an indexed triangle mesh in plain types (what a Solid tessellates to, what the mesh
// exports write), and the two checks that tell whether it bounds a volume: open edges and the
// signed volume.
//
// Owns: the mesh value type and its closedness and volume measures.
// Thread-safety: value type; the functions are pure.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "storage/feature.hpp"

namespace asbuilt {

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside

  // Appends `other`, its indices moved past this mesh's vertices.
  void Append(const TriangleMesh& other);
};

// Directed edges that no triangle traverses the other way, plus edges used more than once in the
// same direction: 0 for a closed, consistently oriented (manifold) mesh.
std::uint64_t CountUnpairedEdges(const TriangleMesh& mesh);

// Σ over triangles of (a · (b × c)) / 6 (the divergence theorem): the enclosed volume of a closed
// mesh wound counter-clockwise seen from outside, positive.
double SignedVolume(const TriangleMesh& mesh);

// Merges vertices at exactly the same position (indices renumbered, first occurrence kept): the
// form a mesh read from a file without shared vertices (STL) is checked in.
TriangleMesh WeldIdentical(const TriangleMesh& mesh);

}  // namespace asbuilt
