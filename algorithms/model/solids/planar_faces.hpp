// PlanarFaces: a solid's planar faces as planes with their triangles — what registration takes of
// a solid model (seed 001 §4.3.1 finds the planes of M^S; a B-rep states them exactly, so they are
// read from the faces rather than clustered from a tessellation).
//
// Owns: walking the B-rep's faces (TopExp order), keeping those whose surface is a plane, with the
// outward normal (the surface's normal turned by the face's orientation), a point of the plane,
// the face's area and its tessellation at `chordal_tolerance`. OCCT stays in the .cpp.
// Thread-safety: as Solid::Tessellate (meshes a copy of the topology).
#pragma once

#include <cstdint>
#include <vector>

#include "algorithms/model/solids/solid.hpp"
#include "algorithms/model/solids/triangle_mesh.hpp"

namespace asbuilt {

struct PlanarFace {
  std::uint32_t face = 0;  // the face's number among all the solid's faces, TopExp order
  Vec3 normal{0, 0, 1};    // unit, out of the solid
  Vec3 point{};            // on the plane
  double area = 0;
  TriangleMesh mesh;  // the face's triangles (its own vertices)
};

// kInvalidArgument for a tolerance ≤ 0; kUnsupported when OCCT fails or a planar face does not
// mesh.
Result<std::vector<PlanarFace>> PlanarFaces(const Solid& solid, double chordal_tolerance);

}  // namespace asbuilt
