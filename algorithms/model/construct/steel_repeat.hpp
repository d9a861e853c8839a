// Bars that detection found no plane on, found as copies of the frame's other bars where the
// points hold them: the steel search's last step (steel_search.hpp), seed 000 Fig 12's copying of
// occluded members turned into a hypothesis the scan tests.
//
// Owns: the copy hypotheses and their test. A structure repeats at its frame's pitch: the
// displacements between found members of one section and direction (a rack's columns 6 m apart
// along it, 6 m across) are the candidate shifts; every found bar (a square bar: an X-brace's
// diagonal) shifted by each is a hypothesis unless a member is already there. The hypothesis
// stands where the scan points lie on its outline: points near its box in its frame (along, side,
// up), placed across within `refine` of the shift where they lie on the outline best (the pitch
// of the found members is a few mm off), binned along it; it is a member when bins holding
// `min_bin_points` on its outline (within `tolerance`; twice as many as lie off it, inside the
// steel or up to `beside` past its edges — a wall there goes on past them) cover `min_cover` of its
// length and hold `min_points` in all, cut at its outermost such points (within `end_reach` past
// the source's length). Its sources are the scans of those points (primitive label 0: placed by
// points, not by a detected surface), so that `model auto --replace` takes it back with the rest;
// flagged points (mixed pixels) are left out. Why: an X-brace 5–10 m from the two stations beside
// it, seen at 60–70° from its broad face's normal, holds ~400 points a face a station, 2–3 cells
// across, on which detection's seed windows fit no plane — and the steel search starts from planes
// — while the same braces of the bays beside the stations are found whole. On the four-station
// rack: bay 4's four braces. Complexity: O(bars × shifts) point queries of a bar's box; O(points ×
// placements) each. Thread-safety: pure function (the point query's own).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "algorithms/model/construct/model_input.hpp"
#include "storage/feature.hpp"

namespace asbuilt {

struct SteelRepeatOptions {
  double tolerance = 0.006;  // metres: a point this near the outline is on it (2τ)
  double refine = 0.012;     // metres across the axis the copy is placed within
  double refine_step = 0.002;
  // Metres about the outline looked at: a face going on past the bar's edges is a wider surface
  // (a wall), not the bar.
  double beside = 0.05;
  double bin = 0.1;  // metres along the axis
  std::uint32_t min_bin_points = 3;
  double min_cover = 0.5;  // of the length: bins on the outline
  std::uint64_t min_points = 300;
  double min_shift = 1.0;  // metres: nearer members are not the frame's pitch
  double merge = 0.05;     // metres: shifts this close are one
  double end_reach = 0.3;  // metres past the source's ends the copy may reach
};

struct SteelRepeatResult {
  // The copies found, ids unset; sources: the scans of the points on each one's outline (label 0),
  // none where the query knows no scans.
  std::vector<Feature> members;
  std::uint64_t hypotheses = 0;        // copies tested against the points
  std::uint64_t flagged_left_out = 0;  // flagged points left out of the tests' queries
};

// `members`: the steel search's (any kind); only square bars are copied, by the shifts between
// its other members.
SteelRepeatResult FindRepeatedBars(std::span<const Feature> members,
                                   const SteelRepeatOptions& options, const PointsInBox& points);
// The same on points with their flags and scans: flagged ones left out, the copies' sources named.
SteelRepeatResult FindRepeatedBars(std::span<const Feature> members,
                                   const SteelRepeatOptions& options,
                                   const FlaggedPointsInBox& points);

}  // namespace asbuilt
