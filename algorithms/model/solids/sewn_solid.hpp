// SewnSolid: a closed triangle mesh as a B-rep solid (seed 001 §4.7's mesh-to-solid operator
// M→S): one planar face per triangle, sewn into shells (BRepBuilderAPI_Sewing), each shell made a
// solid and oriented outward (BRepLib::OrientClosedSolid), checked (BRepCheck_Analyzer) and its
// volume compared with the mesh's signed volume.
//
// Owns: the sewing and its checks. It does not judge the mesh (algorithms/update/mesh_validity
// does, before it is called); what sewing finds wrong is refused here.
// Thread-safety: pure function; meshes of different calls may be sewn in parallel.
#pragma once

#include "algorithms/model/solids/solid.hpp"
#include "algorithms/model/solids/triangle_mesh.hpp"
#include "storage/status.hpp"

namespace asbuilt {

// The solid bounded by `mesh` (counter-clockwise seen from outside; several disjoint shells give
// several solids in one). kInvalidArgument for an empty mesh; kUnsupported when sewing leaves free
// or multiple edges, a shell does not close, the result fails BRepCheck, or its volume differs
// from the mesh's signed volume by more than `volume_tolerance` relative.
Result<Solid> SewnSolid(const TriangleMesh& mesh, double volume_tolerance = 1e-9);

}  // namespace asbuilt
