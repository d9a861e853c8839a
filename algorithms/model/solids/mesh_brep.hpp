// MeshBrep: a closed triangle mesh as a B-rep solid, built directly on the mesh's own topology
// (seed 001 §4.7's mesh-to-solid operator M→S) — one TopoDS_Vertex per mesh vertex, one
// TopoDS_Edge per mesh edge (shared by the two faces it bounds), and planar faces: edge-connected
// triangles coplanar within a tolerance merged into one planar face (with holes), so that a
// box-like model with a damaged patch stays a small B-rep. No sewing: the mesh's vertices are
// shared exactly, so its topology is the B-rep's.
//
// Owns: grouping triangles into planar faces, their boundary loops (outer and holes), building the
// shells and solids, and checking the result (BRepCheck_Analyzer; volume equal to the mesh's
// signed volume). It does not judge the mesh (algorithms/update/mesh_validity does, before it is
// called). Thread-safety: pure function; different meshes may be built in parallel.
#pragma once

#include <cstdint>

#include "algorithms/model/solids/solid.hpp"
#include "algorithms/model/solids/triangle_mesh.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct MeshBrepOptions {
  // Triangles join a planar face while every corner lies within this distance (metres) of the
  // face's plane; < 0: 1e-10 of the mesh's bounding-box diagonal (rounding only, so the solid's
  // volume stays the mesh's within 1e-9). 0 merges nothing: one face per triangle.
  double coplanar_tolerance = -1;
  double volume_tolerance = 1e-9;  // relative, solid against mesh
};

struct MeshBrepSolid {
  Solid solid;
  std::uint64_t faces = 0;         // planar B-rep faces
  std::uint64_t merged_faces = 0;  // of them, faces of more than one triangle
  std::uint64_t edges = 0;         // B-rep edges (mesh edges between different faces)
  std::uint64_t split_faces = 0;   // coplanar groups whose boundary touched itself at a vertex,
                                   // left as one face per triangle
};

// The solid bounded by `mesh` (counter-clockwise seen from outside; several disjoint shells give
// several solids in one). kInvalidArgument for an empty mesh or one whose edges are not each in
// exactly two triangles traversed both ways; kUnsupported when OCCT fails, the result fails
// BRepCheck, or its volume differs from the mesh's signed volume by more than
// `volume_tolerance` relative.
Result<MeshBrepSolid> MeshBrep(const TriangleMesh& mesh, const MeshBrepOptions& options = {});

}  // namespace asbuilt
