// How far an open pipe end goes on in the scan points past where detection's region stopped: a
// pipe resting on a beam is hidden behind the beam from a station below it (about 1 m of the
// rack's overhanging pipe ends, seen again past the beam as a strip of a few points a cell) and
// the lattice growth does not cross the hidden length, nor does a seed window fit the strip.
//
// Owns: the continuation test. Points within `tolerance` of the pipe's radius about its axis,
// beyond the end, are binned along the axis; a bin holding `min_bin_points` whose directions
// about the axis cover `min_bin_coverage` is on the pipe; a run of such bins `min_run` long or
// more, at most `max_gap` past the last one taken (the end itself first), moves the end to the
// farthest point of the run. Why runs and coverage: other surfaces cross the radius too (the
// floor a riser stands over, the top of a shoe, a pipe meeting the axis) but over one bin or a
// narrow sector. A bin whose points inside the pipe's radius outnumber those on it is a surface
// across the axis (a wall, a floor, a crossing pipe), and one whose points just outside the radius
// (out to the size's flange) go round the axis over `min_collar_coverage` is a flange or a
// fitting the rim search did not take (the faces of a pair back to back): the search stops there.
// Why so wide: a shoe under the pipe shows its faces over about 100° below it, a flange all
// round where it is seen. The collar's coverage is the least left when any one of its points is
// left out (flange_search.hpp's CoverageLeavingOneOut): on the noisy rack (1 % outliers, mixed
// pixels) four stray points about the 80A line at x = 19.9 covered 157°, 108° leaving one out,
// and stopped its end 8.9 m short of the pair it runs to.
// Complexity: O(points).
// Thread-safety: pure function.
#pragma once

#include <cstddef>
#include <span>

#include "storage/feature.hpp"

namespace asbuilt {

struct EndSearch {
  Vec3 end{}, outward{1, 0, 0};  // the open end's axis point and the axis out of the pipe (unit)
  double radius = 0;             // the pipe's outside radius
  double reach = 7.0;            // metres past the end looked at (at most)
  double tolerance = 0.006;      // radial, metres
  double bin = 0.1;              // metres along the axis
  // The hidden length bridged: a pipe over a 250 mm beam seen from 2.6 m below and 6 m away is
  // hidden for about 1 m past the beam.
  double max_gap = 1.5;
  double min_run = 0.3;
  std::size_t min_bin_points = 4;
  double min_bin_coverage = 0.5;     // radians (about 30°)
  double collar_radius = 0;          // the size's flange's outside radius (0: the radius + 50 mm)
  double min_collar_coverage = 2.4;  // radians (about 137°), leaving one point out
};

// Metres the pipe goes on past the end (0: not at all), at most search.reach.
double FindEndExtension(const EndSearch& search, std::span<const Vec3> points);

}  // namespace asbuilt
