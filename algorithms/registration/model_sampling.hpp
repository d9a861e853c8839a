// Points on a model's triangles for ICP against a model (pair_register.hpp RegisterScanToModel):
// the model side of scan-to-model registration, where the scan side is a voxel sample
// (scan_cloud.hpp).
//
// Owns: an even grid of points on each triangle (laid along its longest edge, so a long thin
// triangle — a monument's 30 m × 2 m riser halves — gets points in proportion to its area, not to
// the square of its longest edge), each with the triangle's unit normal; the spacing coarsened by
// √2 until the points fit the bound, so every triangle is sampled (never the first triangles of
// the file only).
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <cstdint>
#include <span>

#include "algorithms/registration/scan_cloud.hpp"
#include "storage/rigid_transform.hpp"

namespace asbuilt {

// How many points SampleTriangles puts on the triangles at `spacing` (degenerate ones none).
std::size_t CountTriangleSamples(std::span<const Vec3> vertices,
                                 std::span<const std::array<std::uint32_t, 3>> triangles,
                                 double spacing);

// Points about `spacing` apart on the triangles (at least one per triangle, its centroid), each
// with its triangle's unit normal (from its winding); the spacing grows by √2 while the points
// would exceed `max_points` (cloud.voxel says the one used). Degenerate triangles are skipped and
// counted in `no_normal_skipped`. REQUIRES: every index names a vertex; spacing > 0.
ScanCloud SampleTriangles(std::span<const Vec3> vertices,
                          std::span<const std::array<std::uint32_t, 3>> triangles, double spacing,
                          std::size_t max_points);

}  // namespace asbuilt
