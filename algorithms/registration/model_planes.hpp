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

// The planes of a mesh model's faces, as a STEP model's. Triangles are grown into flat patches
// over their shared edges: a triangle joins while its normal (from its winding) lies within p_T of
// the patch's first triangle and its vertices within `merge_distance` of that triangle's plane, so
// a smooth curve does not creep in facet by facet. A patch narrower than `min_face_width` across
// (√(12 λ₂) of its area's in-plane moments: a rectangle's shorter side) is left out, as are all
// but the `max_faces` largest by area: the facets of a tessellated cylinder or torus are strips,
// no plane. Kept patches are sampled and merged as STEP faces are. For CAD-like meshes of a few
// large triangles (the simulator's `--model-out`: the monument's 60, the hall's walls, floor and
// pilasters among 378 k facets), where the Gauss-map clustering over vertices (FindMeshPlanes)
// finds no plane of N_r vertices. Left-out patches are counted in `discarded_clusters` and their
// triangles in `discarded_points`. kInvalidArgument for a triangle naming a vertex the mesh lacks.
// Cost: linear in the triangles, then quadratic in the kept patches (MergeCoplanar).
Result<GaussMapPlanes> FindMeshFacePlanes(
    std::span<const Vec3> vertices, std::span<const std::array<std::uint32_t, 3>> triangles,
    const GaussMapOptions& options = GaussMapOptions::ForModels(), double min_face_width = 0.1,
    std::size_t max_faces = 20000);

// The planes of a mesh model, whatever its tessellation: its faces' planes (FindMeshFacePlanes
// with p_T of GaussMapOptions::ForModels and `options`' cell and merge distance) joined with the
// Gauss-map clustering of its vertices (FindMeshPlanes with `options`: finely tessellated or
// scanned surfaces). A clustered plane that lies on a face plane (normals within the larger p_T,
// each centroid within max(merge_distance, 3 rms) of the other's plane) adds its points and
// support to that plane rather than standing as a second one; it counts in `merged`. Errors as
// the two calls'.
Result<GaussMapPlanes> FindMeshModelPlanes(std::span<const Vec3> vertices,
                                           std::span<const std::array<std::uint32_t, 3>> triangles,
                                           const GaussMapOptions& options = GaussMapOptions{});

}  // namespace asbuilt
