// Internal to automatic modelling (auto_model.cpp, run_flanges.cpp): the straight pieces of pipe
// while the model is made, the flange candidates on them, and the axis helpers both use. Not a
// public header: Eigen types, and the steps' own data.
// Thread-safety: value types and pure functions.
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <deque>
#include <numbers>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "algorithms/model/construct/auto_model.hpp"
#include "algorithms/vec3_eigen.hpp"

namespace asbuilt::pipe_runs {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

constexpr double kDegree = std::numbers::pi / 180;

// A straight piece of pipe while the model is made: its axis from a to b, its size and sources.
struct Segment {
  PipeSize size;
  V a, b;
  std::vector<FeatureSource> sources;
  bool a_joined = false, b_joined = false;
  // The family (ASME or JIS) was decided by flanges found on the run (pipe_family.hpp); else,
  // where the diameter fits both, the other family's size name (reported as ambiguous).
  bool family_decided = false;
  std::string ambiguous_with;
  double Length() const { return (b - a).norm(); }
  V Dir() const { return (b - a).normalized(); }
};

struct FlangeCandidate {
  FeatureSource source;  // the detected cylinder, or (found in the points) the run's first
  bool detected = true;
  FlangeSize flange;
  V centre, dir;
  double length;
  // Whether its outside diameter was measured (a detected cylinder, a rim): found by its faces
  // only, the flange is the run's family's and votes for none.
  bool decides_family = true;
  // Found by one face alone (FindFlangeFaces): that face, a point on the axis. Where the flange
  // closes the line it is the flange's back, and the flange lies one thickness past it: the
  // candidate's extent is a pair's width put beyond the face, two thicknesses (of the family
  // guessed then), which placed the noisy rack's 80A riser's blind flange 31 mm low.
  std::optional<V> face_seen{};
};

// The far face of a flange pair placed at a run's end where the line goes on past it: the pipe
// beyond is bolted to it (an open end facing it within the joint gap is moved to it).
struct FreeFace {
  V point, out;   // the face's centre on the axis; the direction away from the pair
  PipeSize size;  // of the run the pair is on (the pipe beyond takes its family when undecided)
  bool family_decided = false;
};

inline FeatureSource SourceOf(const ModelInputPrimitive& p) {
  return {p.scan_id, p.label, p.points};
}

inline double LineDistance(const V& point, const V& line_point, const V& line_dir) {
  const V w = point - line_point;
  return (w - line_dir * line_dir.dot(w)).norm();
}

inline double Tolerance(const AutoModelOptions& options, double diameter) {
  return std::max(options.construct.axis_tolerance, 0.1 * diameter);
}

// Distance from x to the nearer end of s beyond which x lies (negative: x inside s).
inline double Beyond(const Segment& s, const V& x) {
  const double t = (x - s.a).dot(s.Dir());
  return std::max(-t, t - s.Length());
}

// Whether a segment holds the axis through `mid` along `dir` already: parallel within 2°, on it
// within its size's tolerance, `mid` within `reach` of its extent — a pipe detection found there,
// so a branch or an elbow's leg the points show is known.
inline bool AxisHeld(const std::vector<Segment>& segments, const V& mid, const V& dir, double reach,
                     const AutoModelOptions& options) {
  return std::any_of(segments.begin(), segments.end(), [&](const Segment& o) {
    return std::abs(o.Dir().dot(dir)) > std::cos(2 * std::numbers::pi / 180) &&
           LineDistance(mid, o.a, o.Dir()) < Tolerance(options, o.size.outer_diameter) &&
           Beyond(o, mid) < reach;
  });
}

// A cylinder the points show, as detection would give it: its axis from `foot` along `dir`, its
// extent `from`–`to` along it, credited to `s`'s first source (the run it was looked for from).
inline ModelInputPrimitive CylinderOfPoints(const Segment& s, const V& foot, const V& dir,
                                            double diameter, double from, double to,
                                            std::uint64_t points) {
  ModelInputPrimitive p;
  p.scan_id = s.sources.front().scan_id;
  p.label = s.sources.front().primitive_label;
  p.surface.type = PrimitiveType::kCylinder;
  p.surface.axis_point = A(foot);
  p.surface.axis_dir = A(dir);
  p.surface.radius = 0.5 * diameter;
  p.axial_min = from;
  p.axial_max = to;
  p.points = points;
  return p;
}

inline Feature PipeFeatureOf(const Segment& s) {
  Feature f;
  f.geometry = PipeFeature{A(s.a), A(s.b), s.size.outer_diameter, 0};
  f.standard = {s.size.standard, s.size.name, TabulatedWall(s.size)};
  f.sources = s.sources;
  return f;
}

// Step 1: what each cylinder is.
struct Classified {
  std::vector<std::pair<const ModelInputPrimitive*, PipeSize>> pipes;
  std::vector<FlangeCandidate> flanges;
  std::vector<Feature> round_bars;  // thin cylinders that are solid steel (round_bar.hpp)
};

// The points of the box [lo, hi] not on the surface of a segment other than `run` (within 20 mm
// of it, over its extent and 0.1 m on): a parallel pipe beside the run seeds no branch, the run
// under a branch's end is no flange face.
std::vector<Vec3> OutsideOtherSegments(const std::vector<Segment>& segments, const Segment& run,
                                       std::vector<Vec3> points, const V& lo, const V& hi);

// Step 2a: each run's catalogue flange looked for in the points around it (flange_search.hpp: its
// rims and its faces), where detection found none; an ambiguous run's (pipe_family.hpp) for
// both families' flanges, the rim's measured radius choosing.
void SearchRims(const std::vector<Segment>& segments, const StandardsCatalogue& catalogue,
                const AutoModelOptions& options, const PointsInBox& points, Classified& classified,
                AutoModel& model);

// Step 2a'': each run whose diameter fits both families takes the family its flanges vote for
// (pipe_family.hpp); one with no flange to decide keeps its size and is marked ambiguous.
void DecideFamilies(const Classified& classified, const StandardsCatalogue& catalogue,
                    const AutoModelOptions& options, std::vector<Segment>& segments);

// Step 2b: each flange onto the segment it is coaxial with: a pair back to back inside a run
// (cutting it), a pair at a run's end where the line goes on past it (a coaxial segment, or with
// points the pipe's surface beyond: its far face then in `free_faces`), else one blind flange.
void PlaceFlanges(const Classified& classified, const StandardsCatalogue& catalogue,
                  const AutoModelOptions& options, const PointsInBox& points,
                  std::vector<Segment>& segments, std::vector<Feature>& features,
                  std::vector<FreeFace>& free_faces, AutoModel& model);

// Step 3b: between two open ends of one line that face each other across a gap of up to the
// joint gap (the line goes on: something there hides the pipe), a flange pair where the points
// show a face of one (FindFlangeFaces with 5 points over 143°: a flange straight over a station
// or over a shoe shows its face in a few points, its rim in none); both ends moved to it. Where no
// face shows and both are of one size, the pipe goes on hidden there (a shoe and its beam hide
// 0.5 m of it from every station on the noisy rack's NPS 3 line at x = 30): one pipe.
void PairsInGaps(const StandardsCatalogue& catalogue, const AutoModelOptions& options,
                 const PointsInBox& points, std::vector<Segment>& segments,
                 std::vector<Feature>& features, AutoModel& model);

// Step 3c (before 3b): a pair inside a segment where the line's surface is hidden for 0.15 m up
// to the joint gap and a few points show a face there (as between two ends, step 3b): detection
// fitted one cylinder across the pair, or an end moved on along the points across it
// (end_search.hpp), as the noisy rack's NPS 3 line at x = 24 (mixed pixels between the faces);
// the segment cut there.
void PairsInHiddenStretches(const StandardsCatalogue& catalogue, const AutoModelOptions& options,
                            const PointsInBox& points, std::vector<Segment>& segments,
                            std::vector<Feature>& features, AutoModel& model);

// Step 2a''': at each segment end, the pipe an elbow turns into, looked for in the points where
// detection found none (elbow_search.cpp): the branch test (branch_search.hpp) on the line past
// the end, out to the long-radius elbow's tangent and the joint gap, outside the elbow's bend
// radius; a leg of the end's DN meeting the line at a right angle whose axis no segment holds is
// a cylinder of the points (stored in `found`, its source the segment's first), classified as a
// pipe, so that the joint search makes the elbow from the two pipes (construct.hpp, Fig 11a) and
// trims or extends both to its ports. Whether any was found.
bool SearchElbowLegs(const std::vector<Segment>& segments, const StandardsCatalogue& catalogue,
                     const AutoModelOptions& options, const PointsInBox& points,
                     std::deque<ModelInputPrimitive>& found, Classified& classified,
                     AutoModel& model);

// The free face an open end (at `end`, the axis out of the pipe `out`, of DN `dn`) meets: on its
// axis within `tolerance`, ahead of it by up to `gap`, facing it. Its distance ahead, or −1;
// `index` (when given) set to the face's.
double FreeFaceAhead(const std::vector<FreeFace>& free_faces, const V& end, const V& out, int dn,
                     double tolerance, double gap, std::size_t* index = nullptr);

}  // namespace asbuilt::pipe_runs
