// Automatic modelling of piping from detected primitives (seed 000 §6's goal; the construction
// rules of §5.3.2): cylinders become standard pipes, flanges and straight runs; runs whose axes
// meet are joined by elbows, tees and reducers sized by the standards; what cannot be explained
// is listed with the reason.
//
// Owns: the world-frame input (a detected primitive of some scan), the rules that classify,
// merge and connect, and the result. The steps:
//   1. Each cylinder is a flange (its diameter a catalogue flange's, short along its axis,
//      coaxial with a pipe of the flange's size), a pipe (its diameter a standard pipe's within
//      the tolerance), or unexplained (too large for a pipe: a vessel; no standard size).
//   2. Pipes of one size on one axis line, from every scan, are one run when the gaps between
//      their extents are under `max_run_gap` (occlusion by steel in front); with scan points
//      given, each run is searched for tee branches detection missed (branch_search.hpp; each
//      found one a pipe, the runs merged again), each end for the pipe an elbow turns it into
//      (elbow_search.cpp, likewise) and each run for the rims and faces of its catalogue
//      flange (both families' where its diameter fits both: the rims decide its family,
//      pipe_family.hpp); a run is cut at each flange on it, a pair of flanges back to back
//      inside it or where the line goes on past its end (a coaxial pipe, or the pipe's surface
//      in the points), else one blind flange closing the end.
//   3. Pipe ends are joined, nearest first: an elbow where two axes meet beyond both ends (each
//      end within the elbow's tangent plus `max_joint_gap` of the meeting point), a tee where a
//      branch's axis meets a run inside it at a right angle, a reducer between coaxial pipes of
//      two sizes facing each other within the reducer's length plus `max_joint_gap` (with scan
//      points, slid to where its profile fits them: reducer_search.hpp). Each
//      construction is algorithms/model/construct/construct.hpp's, so joined parts share ports.
//   3a. With scan points, each pipe end no fitting joined goes on along the points on its surface
//      past where detection stopped, across hidden lengths up to 1.5 m (end_search.hpp), and on
//      to a flange pair's far face within `max_joint_gap`; two open ends of one line facing
//      each other within it meet at a pair where a few points show its face (run_flanges.cpp).
//   4. Ports that meet are recorded as connections, both ways.
//   5. With scan points, steel members (H, channel, angle) from the detected planes and the points
//      around them (steel_search.hpp), after the piping.
// Complexity: O(c²) in the cylinders c (pairs of axes), O(p log p) in the ports.
// Thread-safety: pure function.
#pragma once

#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "algorithms/model/construct/construct.hpp"
#include "algorithms/model/construct/model_input.hpp"
#include "algorithms/model/construct/pipe_family.hpp"
#include "algorithms/model/construct/round_bar.hpp"
#include "algorithms/model/construct/steel_search.hpp"
#include "storage/feature.hpp"

namespace asbuilt {

struct AutoModelOptions {
  ConstructOptions construct;
  double max_pipe_diameter = 0.65;  // above NPS 24: a vessel or a tank, not a pipe
  double max_flange_length = 0.2;   // metres along the axis: longer is a pipe
  double max_run_gap = 2.0;         // metres between extents of one run
  double max_joint_gap = 1.0;       // metres of missing data at an elbow, tee or reducer
  std::uint64_t min_points = 0;     // primitives with fewer points are left out (and counted)
  bool steel = true;                // with points: steel members from the planes
  RoundBarOptions round_bar;        // which thin cylinders are round bars, not pipes
  SteelSearchOptions steel_search;
};

struct UnexplainedPrimitive {
  std::uint32_t scan_id = 0, label = 0;
  std::string type, why;
};

struct AutoModelCounts {
  std::uint64_t pipes = 0, elbows = 0, tees = 0, reducers = 0, flanges = 0, steel = 0;
  std::uint64_t round_bars = 0;      // thin cylinders that are solid round bars (round_bar.hpp)
  std::uint64_t rims_found = 0;      // flanges found by the search of the points, not by detection
  std::uint64_t branches_found = 0;  // tee branches found so (branch_search.hpp)
  std::uint64_t elbow_legs_found = 0;  // pipes an end turns into at an elbow, found so
  std::uint64_t ends_extended = 0;     // open pipe ends moved on along the points (end_search.hpp)
  std::uint64_t gaps_closed = 0;       // two ends of one line facing across a hidden gap, one pipe
  std::uint64_t steel_flagged = 0;  // flagged points the steel search left out (steel_search.hpp)
  std::uint64_t primitives_used = 0, primitives_unexplained = 0, primitives_other = 0;
};

struct AutoModel {
  std::vector<Feature> features;  // ids 1..n in order, connections filled
  std::vector<UnexplainedPrimitive> unexplained;
  // Pipes whose diameter fits an ASME and a JIS size alike and whose run has no flange to tell
  // them apart (pipe_family.hpp): the size given is a guess between the two.
  std::vector<AmbiguousSize> ambiguous;
  AutoModelCounts counts;
};

// Spheres and tori are not modelled here (counted as primitives_other, as the planes are). With
// `points`, each run is also searched for tee branches and for the rims of its size's catalogue
// flange that detection did not find (a rim is a few cells wide at range), reducers are placed
// by them, and (options.steel) steel members are found from the planes (steel_search.hpp), on
// `steel_points` when given (the same points with their flags: mixed pixels left out).
AutoModel ModelPipingAutomatically(std::span<const ModelInputPrimitive> primitives,
                                   const StandardsCatalogue& catalogue,
                                   const AutoModelOptions& options, const PointsInBox& points = {},
                                   const FlaggedPointsInBox& steel_points = {});

// Records in every feature the connections of its ports to the ports of others that meet within
// `distance` (and face each other within 1°). Replaces existing connections.
void ConnectMeetingPorts(std::vector<Feature>& features, double distance);

}  // namespace asbuilt
