// The extruded cover of a region whose border runs over several faces of the model (or is
// curved): closing's covering surface where seed 001 §4.6.2's single plane P folds.
//
// Departs from seed 001 §4.6.2, and why: the seed covers a region by one plane P fitted to its
// border C_i (criterion 1) or by C_i's copy moved along P's normal (criterion 2). Both need C_i's
// projection onto P to be a simple polygon and the patch to be a height field over it; a border
// that runs over two faces of the model at an edge (a breach through a façade and the terrace's
// top) or a curved real border folds under that projection, and the strip then meets the patch.
// But the cover need not lie on P, nor on the model: for material removed H = S − G* = S − C for
// any closed C equal to G* inside S, so the cover only has to lie wholly outside S near the
// border and not fold; for material added H = S ∪ C with the cover wholly inside S. So each
// border vertex c_j is pushed along one direction d (chosen below) until it lies outside S
// (removed) or inside it (added) by a margin, found by sphere tracing the signed distance K to
// the model; the pushed loop is carried on along d to a cap plane normal to d beyond the patch and
// every pushed vertex, f_j = c_j + (h − c_j·d) d, and the cap is the loop's constrained Delaunay
// triangulation in that plane (closing's, as the seed's criterion 2). The criterion 1 cover of the
// seed stays where the border is planar.
//
// The direction: the mean outward model normal at the border (the pseudo-normal at each c_j's
// nearest model point, weighted by its border length and by closeness to the model, so a border
// vertex far from S — an edge the scanner did not see behind — counts little), turned inward for
// material added; then the same tilted by 2.5°–45° in eight azimuths, P's normal and the patch's
// area vector. They are ranked by the patch area that does not face along d (a patch that is a
// height field along d cannot meet its own strip) and by the border length whose model normal
// does not (going along d there would go into the material), then by the tilt; closing tries them
// in that order and takes the first whose G* is valid and clear of the model — along each, the
// patch as it is, then (up to three rounds) less its border triangles facing against d and its
// border slivers (mixed pixels at a V's apex), counted.
//
// Seen from a station (several stations' scans, each region from one of them): for material
// removed, the air the scanner saw inside S lies between the patch and the scanner — every ray
// to a patch point crossed it — so the border is first pushed towards the station (the rays,
// nearly parallel over a region metres across at the station's range): G* ∩ S is then what that
// station saw of the lost material, up to its shadow lines, and the regions of several stations,
// applied in turn, remove the union of what each saw (a space carving). Along the model normal a
// shadow line sweeps off what another station saw (the breach's unseen wall). Not for material
// added: what lies behind an added surface is not seen from its station.
//
// Bounded: no c_j is pushed farther than the patch's own size (the diagonal of its bounding box);
// the strip beyond the pushed loop and the cap must not meet the model (DistanceModel::Intersects),
// so C reaches no other part of S. Either failure is an error naming the vertex or the place.
// Thread-safety: pure functions; the DistanceModel is only read.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "algorithms/model/solids/triangle_mesh.hpp"
#include "algorithms/update/distance_field.hpp"
#include "algorithms/update/region_side.hpp"
#include "storage/status.hpp"

namespace asbuilt {

struct ExtrusionInput {
  const TriangleMesh& patch;                 // the cleaned patch, wound facing the air
  const std::vector<std::uint32_t>& border;  // C_i: indices into patch.vertices, in order
  RegionSide side;
  const DistanceModel& model;  // M^S, signed (closed)
  double offset = 0;           // d of §4.6.2, metres: the cap's distance beyond, and the margin
};

struct ExtrusionDirection {
  Vec3 direction{};       // unit
  double tilt_deg = 0;    // from the mean model normal at the border
  double bad_area = 0;    // fraction of the patch area not facing along the direction
  double bad_border = 0;  // fraction of the border length whose model normal does not
};

// Candidate directions, best first (at most `count`). `plane_normal`: P's normal turned to the
// cover's side. `station`: where the scanner that saw the patch stood (world), if known; for
// material removed the direction towards it comes first (see below). kBadInput when the model is
// not signed (open) or the border has no length.
Result<std::vector<ExtrusionDirection>> ExtrusionDirections(
    const ExtrusionInput& in, const Vec3& plane_normal, std::size_t count = 24,
    const std::optional<Vec3>& station = std::nullopt);

struct Extrusion {
  std::vector<Vec3> f;                    // the cover's border, one per c_j
  double min_push = 0, max_push = 0;      // metres along d until the model's other side (+ margin)
  double min_length = 0, max_length = 0;  // |f_j − c_j|
};

// The border pushed along `direction` (unit) and carried on to the cap plane; kBadInput when a
// vertex does not reach the model's other side within the patch's size or the strip beyond the
// pushed loop meets the model.
Result<Extrusion> ExtrudeBorder(const ExtrusionInput& in, const Vec3& direction);

// kBadInput when one of the cap's triangles (indices into f) meets the model.
Status CheckCapClear(const DistanceModel& model, const std::vector<Vec3>& f,
                     const std::vector<std::array<std::uint32_t, 3>>& cap);

}  // namespace asbuilt
