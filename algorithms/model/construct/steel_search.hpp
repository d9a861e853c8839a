// Steel members (H-sections, channels, angles, square bars) found from detected planes and the scan
// points around them: the automatic modelling's steel (seed 000 §5.3.1's steel sections, snapped to
// JIS G 3192 / ASTM A6 by section_fit.hpp).
//
// Owns: the member hypotheses and their extents. The steps:
//   1. Member directions: a member's faces meet at right angles (a flange's face and the web's,
//      an angle's two legs), so its axis is the cross product of two perpendicular planes'
//      normals. Every pair of detected planes perpendicular within 2° gives one; they are
//      clustered within 1° (weighted by the pair's points).
//   2. Strips: each plane piece's points (within `plane_tolerance` of its plane, in its box) are
//      binned across each member direction lying in the plane; a run of bins no wider than the
//      largest section, whose points reach `min_length` and three times its width along the
//      direction, is a face of a member.
//   3. The section: the points around a strip (the largest section's extent about it, over the
//      strip's length) are projected across the axis; cells of that plane holding points in
//      `persistence` of the strip's axial bins are the member's own profile (a pipe crossing it,
//      a column it meets, show over a short length only), and the cells connected to the strip's
//      across gaps up to `bridge` (from below, a beam's web hides behind its bottom flange) make
//      the profile section_fit.hpp fits.
//   4. The extent: along the axis, from the strip on, bins whose points lie on the fitted outline
//      (more of them than off it, within the bounding rectangle) continue the member across gaps
//      up to `max_gap` where they resume over `resume` metres (a floor crossing past a brace's
//      foot lies on its outline over a few centimetres), as does a run of `continuity` of sparse
//      bins on it (another station's far view where the strip's station is hidden); it is cut at
//      the last point on the outline.
//   4'. Near ties: where the next section scores within `fit.tie_margin` of the best, the one
//      the member's frame-mates (parallel members not on its line) were sized with is taken
//      (section_fit.hpp's BreakNearTie), the member made again from its strip with it. A member
//      explaining under `min_sized_explained` of its profile is not modelled, but is kept for
//      the cuts (the members framing into it end at it).
//   5. Strips of one member (several faces, several scans) give one member: a hypothesis whose
//      axis runs within half its section of a member with more points on its outline is that
//      member (its extent widens it when the section is the same), else dropped.
// Pieces whose box spans more than `max_piece_span` two ways are searched only for diagonal bars
// (step 2': an X-brace's faces are one plane piece; the directions in its plane along which its
// points pile into a narrow strip), and only up to `max_diagonal_piece_points` (floors and walls
// are not fetched). Two bars crossing are not cut at each other (an X-brace's bars are bolted
// where they cross). Last, bars are copied by the shifts between the other members (the frame's
// pitch) and kept where the points hold them (steel_repeat.hpp: braces with no detected plane).
// Complexity: O(planes²) for the directions; per strip, one point query and O(points).
// Thread-safety: pure function (the point query's own).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "algorithms/model/construct/model_input.hpp"
#include "algorithms/model/construct/section_fit.hpp"
#include "algorithms/model/construct/steel_repeat.hpp"

namespace asbuilt {

struct SteelSearchOptions {
  SectionFitOptions fit;
  double plane_tolerance = 0.006;  // a piece's points: this near its plane
  double min_length = 1.0;         // metres of a face along the member
  double max_section = 0.65;       // the largest section's extent (W14x90: 0.37 m), with margin
  double max_piece_span = 1.5;     // metres: the second largest extent of a piece's box
  // A piece spanning two ways with at most this many points is searched for diagonal bars
  // (an X-brace's face); larger ones (floors, walls) are not.
  std::uint64_t max_diagonal_piece_points = 30000;
  double cell = 0.01;          // profile cells across the axis
  double axial_bin = 0.1;      // persistence bins along it
  double persistence = 0.3;    // fraction of the strip's bins a profile cell holds points in
  double bridge = 0.3;         // metres between parts of one profile (a hidden web)
  double extent_bin = 0.05;    // the finest bins of the extent along the axis
  double extent_points = 6;    // a bin holds this many of the strip's face points, or is wider
  double max_gap = 0.6;        // metres of occlusion the extent crosses
  double resume = 0.2;         // metres of bins on the outline past a gap that continue it
  double continuity = 0.3;     // metres of sparse bins on the outline that continue it
  double min_explained = 0.7;  // of the profile's points within τ of the fitted outline
  // A member explaining less is not sized (not modelled), but it is steel where it stands: the
  // members framing into it are still cut at it. Every member sized right on the rack explains
  // 0.85 or more, clean and noisy; the noisy rack's bent 8 columns, seen along their webs
  // through mixed pixels, 0.70 and 0.71 (as H 440×300, placed 71 mm off, and W12x65).
  double min_sized_explained = 0.8;
  // Across, a member this near the line two or more of its section share is on it, where its fit
  // allows (SnapToRows in steel_search.cpp).
  double row_reach = 0.02;
  double max_inside = 0.1;           // inside the steel (mixed pixels behind its edges)
  std::uint64_t min_points = 300;    // a strip's points
  std::uint8_t points_per_cell = 4;  // of the profile: dense faces do not outweigh sparse ones
  std::size_t max_profile_points = 3000;
  SteelRepeatOptions repeat;  // bars with no plane, copied by the frame's pitch (steel_repeat.hpp)
};

struct SteelSearchResult {
  std::vector<Feature> members;  // steel features with their sources; ids unset
  std::uint64_t directions = 0, strips = 0, fitted = 0;
  std::uint64_t repeated = 0;  // bars found as copies of others where the points hold them
  // Flagged points (mixed pixels) left out of the point queries, a point once per query reaching
  // it: behind a member's edges they lie inside its section, where no beam passes through steel.
  std::uint64_t flagged_left_out = 0;
};

// `primitives`: every scan's (only planes are used, with their piece boxes).
// Every point of `points` is used.
SteelSearchResult FindSteelMembers(std::span<const ModelInputPrimitive> primitives,
                                   const StandardsCatalogue& catalogue,
                                   const SteelSearchOptions& options, const PointsInBox& points);
// The points with flags: the flagged ones are left out of every step (strips, profiles and the
// section fit, extents, cuts, copies) and counted.
SteelSearchResult FindSteelMembers(std::span<const ModelInputPrimitive> primitives,
                                   const StandardsCatalogue& catalogue,
                                   const SteelSearchOptions& options,
                                   const FlaggedPointsInBox& points);

}  // namespace asbuilt
