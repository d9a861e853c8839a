// CloseRegion: seed 001 §4.6's feature formation — an open patch G_i of the sector's mesh (a
// region of material removed or added) closed into a regular mesh G_i* ∈ M¹ that bounds the
// region's volume: border extraction (§4.6.1: the patch's boundary loops; the regular edge
// boundary C_i is the longest, or the one the caller names, the others are gaps and are filled
// with CGAL PMP's triangulate_refine_and_fair_hole), the covering surface F_i (§4.6.2: a plane P
// fitted to C_i; C_i within ε of P: criterion 1, C_i projected onto P moved out by d; else
// criterion 2, a copy of C_i moved by d along P's normal; either triangulated by CGAL's 2D
// constrained Delaunay in P's frame, non-convex, C_i's edges its constraints) and encapsulation
// (§4.6.3: the strip between C_i and F_i's border, vertex to vertex), wound outward and checked by
// CheckMeshValidity. Given the model M^S, a border off its plane (or whose criterion 1 cover
// fails) is closed by the extruded cover instead (criterion 3, region_extrusion.hpp: where and
// why it departs from §4.6.2), criterion 2 its fallback.
//
// The cover lies on the side away from the material the patch faces: for material removed (the
// patch inside the model, K < 0) outside the model, for material added (outside, K > 0) inside it,
// so that S − G* or S ∪ G* changes only the region. The patch's triangles must be wound as the
// sector's mesh is, counter-clockwise seen from the air (from the scanner): that and the side say
// which way "out" is.
//
// Owns: the closing parameters, the repairs of an irregular patch (each counted), the choice of
// criterion, the construction of G* and its report. The seed's fallback for irregular patches,
// Poisson reconstruction of the points, is not built: holes are filled and dangling sections cut
// off instead, and what was repaired is counted.
// Thread-safety: pure function.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "algorithms/update/region_side.hpp"
#include "storage/status.hpp"

namespace asbuilt {

class DistanceModel;  // distance_field.hpp

// RegionSide (region_side.hpp): for kRemoved the cover goes outside the model, for kAdded inside.

struct CloseParams {
  double epsilon = 0.2;           // metres: C_i's RMS distance to P below it takes criterion 1
  double offset = 0;              // metres, d; ≤ 0: offset_fraction of C_i's perimeter
  double offset_fraction = 0.02;  // the seed's 2 % of the perimeter
  // The loop that is the regular edge boundary, by its rank in the loops sorted longest first
  // (0: the longest, the seed's "usually bigger than the gaps"); the seed lets the user choose.
  std::size_t boundary_loop = 0;
  // Where the scanner that saw the patch stood (world), if known: a removed region's extruded
  // cover is then pushed towards it first (region_extrusion.hpp: the union of several stations'
  // regions is what they saw of the lost material).
  std::optional<Vec3> station;
};

// One opening of the patch (§4.6: "a set of connected edges not shared by two faces").
struct PatchLoop {
  std::uint64_t edges = 0;
  double length = 0;  // metres
  Vec3 centroid{};    // of its vertices
};

struct CloseReport {
  // The patch as given and what was repaired in it, each counted (nothing dropped silently).
  std::uint64_t patch_triangles = 0, patch_vertices = 0;
  std::uint64_t degenerate_dropped = 0;  // triangles repeating a corner, collinear or duplicated
  std::uint64_t vertices_merged = 0;     // vertices at the same position as another
  std::uint64_t vertices_split = 0;      // copies made to undo non-manifold vertices and edges
  std::uint64_t pinches_separated = 0;   // positions the split copies shared, moved apart
  std::uint64_t components_dropped = 0;  // pieces not joined to the largest one by an edge
  std::uint64_t triangles_dropped = 0;   //   and their triangles
  std::uint64_t gaps_filled = 0;         // loops besides the boundary, filled
  std::uint64_t gap_triangles = 0;       //   with this many triangles
  std::uint64_t gaps_not_faired = 0;     //   of them triangulated without fairing
  std::vector<PatchLoop> loops;          // every opening before filling, longest first
  // The boundary C_i and the covering surface.
  std::uint64_t boundary_vertices = 0;
  double perimeter = 0;  // metres
  double plane_rms = 0;  // C_i's RMS distance to P, metres (compared with ε)
  Vec3 plane_normal{};   // P's unit normal, pointing to the cover's side
  Vec3 plane_point{};    // a point of P: C_i's centroid
  int criterion = 0;     // 1 or 2 (§4.6.2), 3: extruded (region_extrusion.hpp, not the seed's)
  double offset = 0;     // d, metres
  double cover_distance = 0;  // how far from P the cover lies (criterion 1: d beyond C_i; 3: the
                              // longest extrusion)
  // Criterion 3: the direction taken (unit), its tilt from the mean model normal at the border,
  // the directions tried, the shortest extrusion, and why the plane cover failed (if tried).
  Vec3 extrusion_direction{};
  double extrusion_tilt_deg = 0, extrusion_min_length = 0;
  std::uint64_t extrusion_tries = 0;
  std::uint64_t triangles_peeled = 0;  // border triangles facing against it, dropped
  std::string plane_error;
  // G*.
  std::uint64_t triangles = 0, vertices = 0;
  double volume = 0;      // signed volume of G*, positive
  double patch_area = 0;  // square metres, after the repairs
  double cover_area = 0;
};

struct ClosedRegion {
  TriangleMesh mesh;  // G*: closed, oriented outward, valid (CheckMeshValidity)
  CloseReport report;
};

// G* of `patch`. With `model` (M^S, closed), a border that is not planar (criterion 2) or whose
// criterion 1 cover fails is closed by the extruded cover of region_extrusion.hpp instead
// (criterion 3); without it, by the seed's criteria only. kBadInput, naming what is wrong: an empty
// or degenerate patch (no triangle with area, no interior vertex), a closed patch (no border), a
// boundary loop rank past the loops, a boundary whose projection onto P crosses itself, a patch
// lying on the cover's own side (wound toward the material or given the wrong side), a G* that is
// not valid (its pathologies named), no extrusion direction that closes it.
Result<ClosedRegion> CloseRegion(const TriangleMesh& patch, RegionSide side,
                                 const CloseParams& params = {},
                                 const DistanceModel* model = nullptr);

}  // namespace asbuilt
