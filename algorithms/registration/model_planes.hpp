// The planes of a solid model (seed 001 §4.3.1 on M^S, the model side of registration): its
// planar B-rep faces, exactly (algorithms/model/solids/planar_faces.hpp), rather than clusters of
// a tessellation.
//
// Owns: turning faces into SupportedPlanes. Each face's triangles are sampled on a grid of half the
// support cell (every sample a point of the plane, k_p = 1), so points, centroid, box and support
// come from the face's area as a scan's come from its points; faces of one plane (a wall's face
// split by an opening's edges, the coplanar faces of two solids) are merged as clusters are
// (plane_accumulator.hpp MergeCoplanar, with the options' p_T: 3° for models, seed 001 §5.1).
// Every planar face is kept, however small (a face is no noise); N_r and k_T do not apply.
// Thread-safety: each call is independent.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "algorithms/registration/gauss_map_planes.hpp"

namespace asbuilt {

// The planes of a STEP file's solids (algorithms/model/solids/model_export.hpp ReadStepSolids),
// in the file's frame, metres, normals out of the solids. Errors of reading the file (kNotFound,
// kBadInput naming it); kBadInput when it holds no solid.
Result<GaussMapPlanes> FindStepPlanes(
    const std::string& path, const GaussMapOptions& options = GaussMapOptions::ForModels());

// The planes of a mesh model's faces, as a STEP model's: each triangle a face (its normal from its
// winding), coplanar triangles merged. For CAD-like meshes of few large triangles (the simulator's
// `--model-out`: 60 triangles for the monument), where the Gauss-map clustering over vertices
// (FindMeshPlanes) finds no plane of N_r vertices. kInvalidArgument for a triangle naming a vertex
// the mesh lacks, or more than `max_triangles` (the merge is quadratic in the faces).
Result<GaussMapPlanes> FindMeshFacePlanes(
    std::span<const Vec3> vertices, std::span<const std::array<std::uint32_t, 3>> triangles,
    const GaussMapOptions& options = GaussMapOptions::ForModels(),
    std::size_t max_triangles = 20000);

}  // namespace asbuilt
