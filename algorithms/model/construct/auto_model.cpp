#include "algorithms/model/construct/auto_model.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <numbers>
#include <numeric>
#include <optional>
#include <set>

#include "algorithms/model/construct/branch_search.hpp"
#include "algorithms/model/construct/end_search.hpp"
#include "algorithms/model/construct/pipe_runs.hpp"
#include "algorithms/model/construct/ports.hpp"
#include "algorithms/model/construct/reducer_search.hpp"
#include "algorithms/model/construct/round_bar.hpp"
#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;
using namespace pipe_runs;  // the runs' data and flange steps (pipe_runs.hpp)

std::optional<FlangeSize> NearestFlange(const StandardsCatalogue& catalogue, double diameter,
                                        double tolerance) {
  const FlangeSize* best = nullptr;
  for (const FlangeSize& f : catalogue.flanges)
    if (!best || std::abs(f.outer_diameter - diameter) < std::abs(best->outer_diameter - diameter))
      best = &f;
  if (!best || std::abs(best->outer_diameter - diameter) > tolerance) return std::nullopt;
  return *best;
}

Classified Classify(std::span<const ModelInputPrimitive> primitives,
                    const StandardsCatalogue& catalogue, const AutoModelOptions& options,
                    const PointsInBox& points, AutoModel& model) {
  Classified out;
  for (const ModelInputPrimitive& p : primitives) {
    if (p.surface.type != PrimitiveType::kCylinder) {
      ++model.counts.primitives_other;
      continue;
    }
    auto unexplained = [&](std::string why) {
      model.unexplained.push_back({p.scan_id, p.label, "cylinder", std::move(why)});
      ++model.counts.primitives_unexplained;
    };
    if (p.points < options.min_points) {
      unexplained("fewer points (" + std::to_string(p.points) + ") than the minimum");
      continue;
    }
    const double diameter = 2 * p.surface.radius, length = p.axial_max - p.axial_min;
    if (diameter > options.max_pipe_diameter) {
      unexplained("diameter " + std::to_string(diameter) +
                  " m is larger than any pipe's: a vessel or a tank");
      continue;
    }
    const V dir = E(p.surface.axis_dir).normalized();
    const V centre = E(p.surface.axis_point) + 0.5 * (p.axial_min + p.axial_max) * dir;
    const double flange_tolerance = std::max(options.construct.snap_tolerance, 0.01 * diameter);
    if (length <= options.max_flange_length) {
      if (auto flange = NearestFlange(catalogue, diameter, flange_tolerance)) {
        out.flanges.push_back({SourceOf(p), true, *flange, centre, dir, length});
        continue;
      }
    }
    const bool long_enough = length >= std::max(diameter, 0.15);
    if (auto bar = RoundBarOf(p, catalogue, options.round_bar, points); bar && long_enough) {
      out.round_bars.push_back(RoundBarFeature(p, *bar));
      continue;
    }
    auto size = SnapPipeDiameter(catalogue, diameter, options.construct.snap_tolerance);
    if (!size.ok()) {
      unexplained(size.status().message());
      continue;
    }
    // A stub of a cylinder: an edge, a bolt, a blip; a beam's underside straight over the
    // scanner, where the lattice bends every surface (0.12 m "pipes" of 27 and 42 mm there).
    if (!long_enough) {
      unexplained("only " + std::to_string(std::lround(1000 * length)) + " mm long for its " +
                  std::to_string(std::lround(1000 * diameter)) +
                  " mm diameter: too short for a pipe");
      continue;
    }
    out.pipes.emplace_back(&p, *size);
  }
  return out;
}

// The size of a run: of its DN, the outside diameter nearest the points-weighted mean of its
// members' fitted diameters (each piece alone may be nearer the other family's).
PipeSize RunSize(const StandardsCatalogue& catalogue,
                 const std::vector<std::pair<const ModelInputPrimitive*, PipeSize>>& pipes,
                 const std::vector<std::size_t>& members) {
  double weighted = 0, weight = 0;
  for (std::size_t m : members) {
    weighted += 2 * pipes[m].first->surface.radius * double(pipes[m].first->points);
    weight += double(pipes[m].first->points);
  }
  const double diameter = weighted / weight;
  PipeSize best = pipes[members[0]].second;
  for (const auto family : catalogue.AllPipes())
    for (const PipeSize& size : family)
      if (size.dn == best.dn &&
          std::abs(size.outer_diameter - diameter) < std::abs(best.outer_diameter - diameter))
        best = size;
  return best;
}

// Step 2: pipes of one size on one line, gaps under max_run_gap, are one segment.
std::vector<Segment> MergeRuns(const Classified& classified, const StandardsCatalogue& catalogue,
                               const AutoModelOptions& options) {
  const auto& pipes = classified.pipes;
  std::vector<std::size_t> parent(pipes.size());
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](std::size_t i) {
    while (parent[i] != i)
      i = parent[i] = parent[parent[i]];
    return i;
  };
  auto axis = [&](std::size_t i) {
    const Primitive& s = pipes[i].first->surface;
    return std::pair{E(s.axis_point), E(s.axis_dir).normalized()};
  };
  auto ends = [&](std::size_t i) {
    const auto [p, d] = axis(i);
    return std::pair{V(p + pipes[i].first->axial_min * d), V(p + pipes[i].first->axial_max * d)};
  };
  for (std::size_t i = 0; i < pipes.size(); ++i)
    for (std::size_t k = i + 1; k < pipes.size(); ++k) {
      // One DN: the family (ASME or JIS, up to 4 mm apart) is decided for the run as a whole.
      if (pipes[i].second.dn != pipes[k].second.dn) continue;
      const auto [pi, di] = axis(i);
      const auto [pk, dk] = axis(k);
      if (std::abs(di.dot(dk)) < std::cos(kDegree)) continue;
      const auto [ka, kb] = ends(k);
      const double tolerance = Tolerance(options, pipes[i].second.outer_diameter);
      if (LineDistance(ka, pi, di) > tolerance || LineDistance(kb, pi, di) > tolerance) continue;
      const auto [ia, ib] = ends(i);
      const double ti0 = std::min((ia - pi).dot(di), (ib - pi).dot(di));
      const double ti1 = std::max((ia - pi).dot(di), (ib - pi).dot(di));
      const double tk0 = std::min((ka - pi).dot(di), (kb - pi).dot(di));
      const double tk1 = std::max((ka - pi).dot(di), (kb - pi).dot(di));
      if (std::max(tk0 - ti1, ti0 - tk1) <= options.max_run_gap) parent[find(k)] = find(i);
    }
  std::map<std::size_t, std::vector<std::size_t>> groups;
  for (std::size_t i = 0; i < pipes.size(); ++i)
    groups[find(i)].push_back(i);
  std::vector<Segment> segments;
  for (const auto& [root, members] : groups) {
    // The line of the member with most points; the extent of them all along it.
    std::size_t best = members[0];
    for (std::size_t m : members)
      if (pipes[m].first->points > pipes[best].first->points) best = m;
    const auto [p, d] = axis(best);
    double t0 = 1e300, t1 = -1e300;
    Segment segment;
    segment.size = RunSize(catalogue, pipes, members);
    for (std::size_t m : members) {
      const auto [ma, mb] = ends(m);
      t0 = std::min({t0, (ma - p).dot(d), (mb - p).dot(d)});
      t1 = std::max({t1, (ma - p).dot(d), (mb - p).dot(d)});
      segment.sources.push_back(SourceOf(*pipes[m].first));
    }
    segment.a = p + t0 * d;
    segment.b = p + t1 * d;
    segments.push_back(std::move(segment));
  }
  return segments;
}

// Step 2a': each run's tee branches looked for in the points around it (branch_search.hpp), where
// detection found no pipe on the branch's axis. A branch found is a cylinder of the points (its
// source the run's first), stored in `found` and classified as a pipe of its snapped size, so
// that merging the runs again joins it to pieces of the branch detection did see farther out.
bool SearchBranches(const std::vector<Segment>& segments, const StandardsCatalogue& catalogue,
                    const AutoModelOptions& options, const PointsInBox& points,
                    std::deque<ModelInputPrimitive>& found, Classified& classified,
                    AutoModel& model) {
  const std::size_t before = found.size();
  for (const Segment& s : segments) {
    if (s.sources.empty() || s.Length() < 0.3) continue;
    const auto flange = FlangeFor(catalogue, s.size, options.construct.flange_rating);
    const double run_radius = 0.5 * s.size.outer_diameter;
    BranchSearch search;
    const V d = s.Dir();
    search.origin = A(s.a);
    search.axis = A(d);
    search.length = s.Length();
    search.run_radius = run_radius;
    // Outside the run's surface, its shoes (0.1 m deep) and its flanges' rims.
    search.inner_radius =
        std::max(run_radius + 0.12, flange ? 0.5 * flange->outer_diameter + 0.03 : 0.0);
    search.axis_tolerance = Tolerance(options, s.size.outer_diameter);
    const double margin = search.reach + 0.5;  // the branch's points on past the seeds' reach
    const V lo = s.a.cwiseMin(s.b) - V::Constant(margin),
            hi = s.a.cwiseMax(s.b) + V::Constant(margin);
    const std::vector<Vec3> near = OutsideOtherSegments(segments, s, points(A(lo), A(hi)), lo, hi);
    for (const Branch& branch : FindBranches(search, near)) {
      const auto size =
          SnapPipeDiameter(catalogue, branch.diameter, options.construct.snap_tolerance);
      if (!size.ok() || size->dn > s.size.dn) continue;
      const V foot = s.a + branch.at * d, dir = E(branch.direction);
      const V mid = foot + 0.5 * (branch.from + branch.to) * dir;
      // A pipe detection found on this axis already: the branch is known.
      if (AxisHeld(segments, mid, dir, 0.5 * (branch.to - branch.from), options)) continue;
      const ModelInputPrimitive p =
          CylinderOfPoints(s, foot, dir, branch.diameter, branch.from, branch.to, branch.points);
      found.push_back(p);
      classified.pipes.emplace_back(&found.back(), *size);
      ++model.counts.branches_found;
    }
  }
  return found.size() > before;
}

// Step 3: a joint between two segment ends (or an end and a run's inside).
enum class JointKind { kElbow, kTee, kReducer };
struct Joint {
  JointKind kind;
  std::size_t first, second;  // elbow: either; tee: run, branch; reducer: either
  double score;               // metres of missing data; smaller first
};

// The fitting whose dimensions bound how far from two ends their joint is looked for: the
// size's own, or for ductile iron (whose AWWA C110/C153 fittings the catalogue lacks) steel's of
// the same DN, so that the joint is found and then said unmade (SayUnmadeDuctileJoint), never
// made with these dimensions.
std::optional<FittingSize> ReachFitting(const StandardsCatalogue& catalogue, const PipeSize& size) {
  if (auto own = FittingFor(catalogue, size)) return own;
  if (FamilyOf(size) != PipeFamily::kDuctile) return std::nullopt;
  for (const PipeSize& steel : catalogue.asme_pipes)
    if (steel.dn == size.dn) return FittingFor(catalogue, steel);
  return std::nullopt;
}

std::vector<Joint> FindJoints(const std::vector<Segment>& segments,
                              const StandardsCatalogue& catalogue,
                              const AutoModelOptions& options) {
  std::vector<Joint> joints;
  for (std::size_t i = 0; i < segments.size(); ++i)
    for (std::size_t k = i + 1; k < segments.size(); ++k) {
      const Segment& si = segments[i];
      const Segment& sk = segments[k];
      const V di = si.Dir(), dk = sk.Dir();
      const double cosine = std::abs(di.dot(dk));
      const double tolerance =
          Tolerance(options, std::min(si.size.outer_diameter, sk.size.outer_diameter));
      if (cosine > std::cos(2 * kDegree)) {  // coaxial: a reducer between two sizes
        if (si.size.dn == sk.size.dn) continue;
        if (LineDistance(sk.a, si.a, di) >
            0.6 * std::abs(si.size.outer_diameter - sk.size.outer_diameter) + tolerance)
          continue;
        const Segment& large = si.size.outer_diameter > sk.size.outer_diameter ? si : sk;
        const auto fitting = ReachFitting(catalogue, large.size);
        const double gap = std::max(Beyond(si, 0.5 * (sk.a + sk.b)) - sk.Length() / 2, 0.0);
        if (fitting && gap <= fitting->reducer_length + options.max_joint_gap)
          joints.push_back({JointKind::kReducer, i, k, gap});
        continue;
      }
      // The axes' closest points.
      const V w = si.a - sk.a;
      const double b = di.dot(dk), denominator = 1 - b * b;
      const double s = (b * dk.dot(w) - di.dot(w)) / denominator;
      const double t = (dk.dot(w) - b * di.dot(w)) / denominator;
      const V xi = si.a + s * di, xk = sk.a + t * dk;
      if ((xi - xk).norm() > tolerance) continue;
      const V x = 0.5 * (xi + xk);
      const double beyond_i = Beyond(si, x), beyond_k = Beyond(sk, x);
      const auto fitting_i = ReachFitting(catalogue, si.size);
      if (!fitting_i) continue;
      if (beyond_i > -0.001 && beyond_k > -0.001 && si.size.dn == sk.size.dn) {
        // The larger of the two bends the axes allow bounds the elbow's tangent.
        const double acute = std::acos(std::clamp(std::abs(di.dot(dk)), 0.0, 1.0));
        const double tangent = std::min(5.0, std::tan(0.5 * (std::numbers::pi - acute))) *
                               fitting_i->elbow_long_radius;
        const double reach =
            std::max(tangent, fitting_i->elbow_long_radius) + options.max_joint_gap;
        if (beyond_i <= reach && beyond_k <= reach)
          joints.push_back({JointKind::kElbow, i, k, beyond_i + beyond_k});
        continue;
      }
      if (cosine > std::sin(5 * kDegree)) continue;  // a tee meets at a right angle
      // A branch may reach into the run by its radius (its points end on the run's far side of
      // the axis when the fit's extent takes in the mixed pixels where they meet).
      const double reach_in_i = 0.5 * si.size.outer_diameter + 0.01;
      const double reach_in_k = 0.5 * sk.size.outer_diameter + 0.01;
      bool i_is_run = beyond_i < 0 && beyond_k > -reach_in_i;
      const bool k_is_run =
          beyond_k < 0 && beyond_i > -reach_in_k && !(i_is_run && beyond_i < beyond_k);
      if (k_is_run) i_is_run = false;  // the run is the one the meeting point lies deeper in
      if (!i_is_run && !k_is_run) continue;
      const Segment& run = i_is_run ? si : sk;
      const Segment& branch = i_is_run ? sk : si;
      const auto fitting = ReachFitting(catalogue, run.size);
      const double reach = (fitting ? fitting->tee_centre_to_end : 0) + options.max_joint_gap;
      if (branch.size.outer_diameter > run.size.outer_diameter + 0.001) continue;
      const double branch_beyond = i_is_run ? beyond_k : beyond_i;
      if (branch_beyond <= reach)
        joints.push_back({JointKind::kTee, i_is_run ? i : k, i_is_run ? k : i, branch_beyond});
    }
  std::sort(joints.begin(), joints.end(),
            [](const Joint& a, const Joint& b) { return a.score < b.score; });
  return joints;
}

Feature Wrap(const Segment& s) {
  return PipeFeatureOf(s);
}

void Store(Segment& s, const PipeFeature& pipe) {
  s.a = E(pipe.start);
  s.b = E(pipe.end);
}

// The segment holding the run's part nearest x, after earlier tees cut it.
std::size_t PartOfRun(const std::vector<Segment>& segments, const std::vector<std::size_t>& parts,
                      const V& x) {
  std::size_t best = parts[0];
  double best_beyond = 1e300;
  for (std::size_t p : parts) {
    const double beyond = Beyond(segments[p], x);
    if (beyond < best_beyond) {
      best_beyond = beyond;
      best = p;
    }
  }
  return best;
}

std::uint64_t Points(const Segment& s) {
  std::uint64_t points = 0;
  for (const FeatureSource& source : s.sources)
    points += source.points;
  return points;
}

// Two segments an elbow joins are of one DN (FindJoints); where their families differ, the one
// seen with more points decides for both.
void UnifyFamily(Segment& a, Segment& b) {
  if (a.size.name == b.size.name) return;
  // One whose flanges decided its family decides for both (pipe_family.hpp).
  const bool a_decides =
      a.family_decided != b.family_decided ? a.family_decided : Points(a) >= Points(b);
  Segment& to = a_decides ? b : a;
  const Segment& from = a_decides ? a : b;
  to.size = from.size;
  to.family_decided = from.family_decided;
  to.ambiguous_with = from.ambiguous_with;
}

// Which end of s is nearer x: true for a.
bool NearA(const Segment& s, const V& x) {
  return (s.a - x).norm() < (s.b - x).norm();
}

// The facing ends of a reducer's pipes (`large`'s a end when large_a, `small`'s likewise) moved
// to where the standard fitting fits the points between them (reducer_search.hpp), so that the
// reducer, centred on the gap, sits there; unchanged when the points do not place it.
void PlaceReducer(Segment& large, bool large_a, Segment& small, bool small_a,
                  const StandardsCatalogue& catalogue, const PointsInBox& points) {
  const auto fitting = FittingFor(catalogue, large.size);
  if (!fitting) return;
  V& large_end = large_a ? large.a : large.b;
  V& small_end = small_a ? small.a : small.b;
  const V u = (small_end - large_end).normalized();
  ReducerSearch search;
  search.origin = A(large_end);
  search.axis = A(u);
  search.large_radius = 0.5 * large.size.outer_diameter;
  search.small_radius = 0.5 * small.size.outer_diameter;
  search.length = fitting->reducer_length;
  const double gap_end = (small_end - large_end).dot(u) - search.length;
  search.from = std::min(0.0, gap_end) - 0.05;
  search.to = std::max(0.0, gap_end) + 0.05;
  const V lo = large_end.cwiseMin(small_end) - V::Constant(search.large_radius + 0.2);
  const V hi = large_end.cwiseMax(small_end) + V::Constant(search.large_radius + 0.2);
  const auto start = FindReducerStart(search, points(A(lo), A(hi)));
  if (!start) return;
  const V origin = large_end;
  large_end = origin + *start * u;
  small_end = origin + (*start + search.length) * u;
}

// The far face of a flange pair placed at s's end (a when at_a: PlaceFlanges), or null.
const FreeFace* PairAtEnd(const std::vector<FreeFace>& free_faces, const Segment& s, bool at_a,
                          const AutoModelOptions& options) {
  const V end = at_a ? s.a : s.b, out = at_a ? V(-s.Dir()) : s.Dir();
  for (const FreeFace& f : free_faces) {
    const double ahead = (f.point - end).dot(out);
    if (f.out.dot(out) > std::cos(2 * kDegree) && ahead > 0 && ahead < 0.15 &&
        LineDistance(f.point, end, out) < Tolerance(options, s.size.outer_diameter))
      return &f;
  }
  return nullptr;
}

// A reducer bolted to the far face of a flange pair at `flanged`'s end (its `flanged_a` end),
// the other pipe's facing end moved to the reducer's far port: the cone is hidden (behind the
// pair, from the stations along the line: the rack's NPS 12 × 10 left the NPS 10 pipe's points
// starting 0.2 m past it). ReducerFromPipes makes it from a stand-in piece of `flanged`'s size
// ending at the face (the gap between them then the standard's H), so that it is concentric or
// eccentric by the axes as any reducer. False where the other pipe's points reach into the
// reducer (more than 5 cm), or it ends more than the joint gap past it, or it cannot be made.
bool ReducerAtPair(const FreeFace& face, Segment& flanged, Segment& other, bool other_a,
                   const StandardsCatalogue& catalogue, const AutoModelOptions& options,
                   std::vector<Feature>& features) {
  const bool flanged_large = flanged.size.outer_diameter > other.size.outer_diameter;
  const auto fitting = FittingFor(catalogue, flanged_large ? flanged.size : other.size);
  if (!fitting) return false;
  const V port = face.point + fitting->reducer_length * face.out;
  V& other_end = other_a ? other.a : other.b;
  const double past = (other_end - port).dot(face.out);
  if (past < -0.05 || past > options.max_joint_gap) return false;
  Segment stand_in = flanged, moved = other;
  stand_in.a = face.point - 0.5 * face.out;
  stand_in.b = face.point;
  // The other pipe's end at the port, on its own axis (an eccentric reducer's offset kept).
  (other_a ? moved.a : moved.b) = other_end - past * face.out;
  const Feature large = PipeFeatureOf(flanged_large ? stand_in : moved);
  const Feature small = PipeFeatureOf(flanged_large ? moved : stand_in);
  auto reducer = ReducerFromPipes(large, small, catalogue, options.construct);
  if (!reducer.ok()) return false;
  reducer->reducer.sources = flanged.sources;
  features.push_back(std::move(reducer->reducer));
  Store(other, flanged_large ? reducer->small : reducer->large);
  (other_a ? other.a_joined : other.b_joined) = true;
  return true;
}

// A joint of ductile-iron pipe the catalogue has no fitting for (its bends and tees, AWWA
// C110/C153, are not tabulated): said, naming one of its pipes' primitives, rather than made with
// steel's ASME B16.9 dimensions. Steel joints that cannot be made stay as they were (unjoined).
void SayUnmadeDuctileJoint(const Segment& s, const Segment& other, const char* kind,
                           const Status& why, AutoModel& model) {
  if (FamilyOf(s.size) != PipeFamily::kDuctile && FamilyOf(other.size) != PipeFamily::kDuctile)
    return;
  if (s.sources.empty()) return;
  model.unexplained.push_back({s.sources[0].scan_id, s.sources[0].primitive_label, kind,
                               "no " + std::string(kind) + " made: " + why.message()});
}

void ApplyJoints(const std::vector<Joint>& joints, const StandardsCatalogue& catalogue,
                 const AutoModelOptions& options, const PointsInBox& points,
                 const std::vector<FreeFace>& free_faces, std::vector<Segment>& segments,
                 std::vector<Feature>& features, AutoModel& model) {
  // parts[i]: the segments segment i has been cut into by tees (itself first).
  std::vector<std::vector<std::size_t>> parts(segments.size());
  for (std::size_t i = 0; i < segments.size(); ++i)
    parts[i] = {i};
  auto joined = [&](Segment& s, bool a) -> bool& { return a ? s.a_joined : s.b_joined; };
  for (const Joint& joint : joints) {
    if (joint.kind == JointKind::kTee) {
      Segment& branch = segments[joint.second];
      const std::size_t run_index =
          PartOfRun(segments, parts[joint.first], 0.5 * (branch.a + branch.b));
      const Segment run = segments[run_index];
      const bool branch_a =
          LineDistance(branch.a, run.a, run.Dir()) < LineDistance(branch.b, run.a, run.Dir());
      if (joined(branch, branch_a)) continue;
      if (branch.size.dn == run.size.dn) branch.size = run.size;  // one DN: the run's family
      auto tee = TeeFromPipes(Wrap(run), Wrap(branch), catalogue, options.construct);
      if (!tee.ok()) {
        SayUnmadeDuctileJoint(branch, run, "tee", tee.status(), model);
        continue;
      }
      tee->tee.sources = run.sources;
      tee->tee.sources.insert(tee->tee.sources.end(), branch.sources.begin(), branch.sources.end());
      features.push_back(std::move(tee->tee));
      Store(branch, tee->branch);
      joined(branch, branch_a) = true;
      // The run's parts either side; one the tee took whole stays as a part of no length
      // (dropped when the features are made).
      Segment before = run, after = run;
      before.b = before.a;
      after.a = after.b;
      if (tee->run_before) Store(before, *tee->run_before);
      if (tee->run_after) Store(after, *tee->run_after);
      before.b_joined = true;
      after.a_joined = true;
      segments[run_index] = before;
      segments.push_back(after);
      parts[joint.first].push_back(segments.size() - 1);
      parts.emplace_back();
      ++model.counts.tees;
      continue;
    }
    // Either segment may have been cut by a tee since: take the part nearer the other.
    const std::size_t first = PartOfRun(
        segments, parts[joint.first], 0.5 * (segments[joint.second].a + segments[joint.second].b));
    const std::size_t second =
        PartOfRun(segments, parts[joint.second], 0.5 * (segments[first].a + segments[first].b));
    Segment& si = segments[first];
    Segment& sk = segments[second];
    const V mid_k = 0.5 * (sk.a + sk.b), mid_i = 0.5 * (si.a + si.b);
    const bool i_a = NearA(si, mid_k), k_a = NearA(sk, mid_i);
    if (joint.kind == JointKind::kReducer && joined(si, i_a) != joined(sk, k_a)) {
      // One end ends at a flange pair (placed because the line goes on past it): the reducer
      // is bolted to the pair's far face.
      const bool i_flanged = joined(si, i_a);
      const FreeFace* face =
          PairAtEnd(free_faces, i_flanged ? si : sk, i_flanged ? i_a : k_a, options);
      if (face && ReducerAtPair(*face, i_flanged ? si : sk, i_flanged ? sk : si,
                                i_flanged ? k_a : i_a, catalogue, options, features))
        ++model.counts.reducers;
      continue;
    }
    if (joined(si, i_a) || joined(sk, k_a)) continue;
    if (joint.kind == JointKind::kElbow) {
      UnifyFamily(si, sk);
      auto elbow = ElbowFromPipes(Wrap(si), Wrap(sk), catalogue, options.construct);
      if (!elbow.ok()) {
        SayUnmadeDuctileJoint(si, sk, "elbow", elbow.status(), model);
        continue;
      }
      elbow->elbow.sources = si.sources;
      elbow->elbow.sources.insert(elbow->elbow.sources.end(), sk.sources.begin(), sk.sources.end());
      features.push_back(std::move(elbow->elbow));
      Store(si, elbow->a);
      Store(sk, elbow->b);
      ++model.counts.elbows;
    } else {
      const bool i_large = si.size.outer_diameter > sk.size.outer_diameter;
      Segment large = i_large ? si : sk, small = i_large ? sk : si;
      if (points)
        PlaceReducer(large, i_large ? i_a : k_a, small, i_large ? k_a : i_a, catalogue, points);
      auto reducer = ReducerFromPipes(Wrap(large), Wrap(small), catalogue, options.construct);
      if (!reducer.ok()) {
        SayUnmadeDuctileJoint(si, sk, "reducer", reducer.status(), model);
        continue;
      }
      reducer->reducer.sources = si.sources;
      features.push_back(std::move(reducer->reducer));
      Store(i_large ? si : sk, reducer->large);
      Store(i_large ? sk : si, reducer->small);
      ++model.counts.reducers;
    }
    joined(si, i_a) = true;
    joined(sk, k_a) = true;
  }
}

// How far an open end goes on along the points (end_search.hpp), within search.reach.
double ExtensionFrom(const EndSearch& search, const PointsInBox& points) {
  if (search.reach <= search.min_run) return 0;
  const V end = E(search.end), out = E(search.outward);
  const double margin = std::max(search.radius + 0.05, search.collar_radius) + search.tolerance;
  const V far = end + search.reach * out;
  const V lo = end.cwiseMin(far) - V::Constant(margin),
          hi = end.cwiseMax(far) + V::Constant(margin);
  return FindEndExtension(search, points(A(lo), A(hi)));
}

// One open end (s's b end when at_b) moved on along the points (end_search.hpp), short of any
// coaxial segment beyond it; one that comes to within the joint gap of a flange pair's far face
// (`free_faces`: the pipe bolted to it, hidden near it behind the flange or a shoe) goes on to
// that face. Whether it moved; `at_reach` set when the points carried it to the search's full
// reach with nothing beyond cutting the reach short (the pipe may go on past it).
bool ExtendEnd(std::vector<Segment>& segments, std::size_t i, bool at_b,
               const StandardsCatalogue& catalogue, const AutoModelOptions& options,
               const PointsInBox& points, const std::vector<FreeFace>& free_faces, bool& at_reach) {
  at_reach = false;
  Segment& s = segments[i];
  EndSearch search;
  search.end = A(at_b ? s.b : s.a);
  const V d = s.Dir(), out = at_b ? d : V(-d), end = E(search.end);
  search.outward = A(out);
  search.radius = 0.5 * s.size.outer_diameter;
  if (const auto flange = FlangeFor(catalogue, s.size, options.construct.flange_rating))
    search.collar_radius = 0.5 * flange->outer_diameter + search.tolerance;
  const double full_reach = search.reach;
  for (std::size_t k = 0; k < segments.size(); ++k) {
    const Segment& o = segments[k];
    if (k == i || o.Length() < 0.001 || std::abs(o.Dir().dot(d)) < std::cos(2 * kDegree) ||
        LineDistance(o.a, end, d) > 0.5 * (o.size.outer_diameter + s.size.outer_diameter))
      continue;
    const double near = std::min((o.a - end).dot(out), (o.b - end).dot(out));
    if (near > -0.001) search.reach = std::min(search.reach, near - 0.01);
  }
  const double tolerance = Tolerance(options, s.size.outer_diameter);
  std::size_t index = 0;
  const double face =
      FreeFaceAhead(free_faces, end, out, s.size.dn, tolerance, search.reach, &index);
  if (face >= 0) search.reach = face;
  const double extension = ExtensionFrom(search, points);
  if (face >= 0 && face - extension <= options.max_joint_gap) {
    (at_b ? s.b : s.a) = end + face * out;
    (at_b ? s.b_joined : s.a_joined) = true;
    // Bolted to the pair, the pipe is of its run's family where its own flanges did not say.
    if (!s.family_decided && free_faces[index].family_decided) {
      s.size = free_faces[index].size;
      s.family_decided = true;
      s.ambiguous_with.clear();
    }
    return true;
  }
  if (extension <= 0) return false;
  (at_b ? s.b : s.a) = end + extension * out;
  at_reach = search.reach == full_reach && extension >= full_reach - 2 * search.bin;
  return true;
}

// Step 3a: each end no fitting joined moved on along the points past where detection stopped
// (ExtendEnd), and searched again from where it got to while the points carry it to the
// search's full reach (7 m): the noisy rack's 80A line, its detected pipe starting at 20.21 m,
// stopped at 13.21 m so, the pipe seen on to its flange pair at 11 m.
void ExtendOpenEnds(std::vector<Segment>& segments, const StandardsCatalogue& catalogue,
                    const AutoModelOptions& options, const PointsInBox& points,
                    const std::vector<FreeFace>& free_faces, AutoModel& model) {
  constexpr int kSearches = 4;
  for (std::size_t i = 0; i < segments.size(); ++i)
    for (const bool at_b : {false, true}) {
      if (segments[i].Length() < 0.001 || (at_b ? segments[i].b_joined : segments[i].a_joined))
        continue;
      bool at_reach = false, moved = false;
      for (int n = 0; n < kSearches && (n == 0 || at_reach); ++n)
        moved =
            ExtendEnd(segments, i, at_b, catalogue, options, points, free_faces, at_reach) || moved;
      if (moved) ++model.counts.ends_extended;
    }
}

}  // namespace

void ConnectMeetingPorts(std::vector<Feature>& features, double distance) {
  struct Entry {
    Port port;
    std::size_t feature;
    std::uint32_t index;
  };
  std::vector<Entry> entries;
  for (std::size_t f = 0; f < features.size(); ++f) {
    features[f].connections.clear();
    const auto ports = FeaturePorts(features[f]);
    for (std::uint32_t i = 0; i < ports.size(); ++i)
      entries.push_back({ports[i], f, i});
  }
  std::sort(entries.begin(), entries.end(),
            [](const Entry& a, const Entry& b) { return a.port.point[0] < b.port.point[0]; });
  for (std::size_t i = 0; i < entries.size(); ++i)
    for (std::size_t k = i + 1;
         k < entries.size() && entries[k].port.point[0] - entries[i].port.point[0] <= distance;
         ++k) {
      if (entries[i].feature == entries[k].feature) continue;
      if (!PortsMeet(entries[i].port, entries[k].port, distance, kDegree)) continue;
      Feature& a = features[entries[i].feature];
      Feature& b = features[entries[k].feature];
      a.connections.push_back({entries[i].index, b.id, entries[k].index});
      b.connections.push_back({entries[k].index, a.id, entries[i].index});
    }
}

// Whether ductile-iron pipe `f` runs into steel member `m`: parallel (2°), its solid overlapping
// the member's section's bounding rectangle (two solids cannot overlap: one is not there; the
// inscribed disc left the rack's bent 7 column's 282 mm cylinder out by 0.2 mm once the column
// stood on its row, steel3).
bool DuctileInsideSteel(const Feature& f, const Feature& m) {
  const auto* pipe = std::get_if<PipeFeature>(&f.geometry);
  const auto* steel = std::get_if<SteelFeature>(&m.geometry);
  if (!pipe || !steel || !f.standard.standard.starts_with("AWWA")) return false;
  const V a = E(pipe->start), b = E(pipe->end), s = E(steel->start), e = E(steel->end);
  const V d = (e - s).normalized();
  if (std::abs((b - a).normalized().dot(d)) < std::cos(2 * kDegree)) return false;
  const V up = E(steel->up).normalized(), side = d.cross(up), w = 0.5 * (a + b) - s;
  const double du = std::max(0.0, std::abs(w.dot(up)) - 0.5 * steel->depth);
  const double ds = std::max(0.0, std::abs(w.dot(side)) - 0.5 * steel->width);
  return std::hypot(du, ds) < 0.5 * pipe->outer_diameter;
}

// A ductile-iron size snapped by a cylinder fitted to a steel member's faces (the rack's H 300
// column at bent 7: a 282 mm cylinder against its flange, ductile 10 in.): the pipe and the
// flanges made on its primitives are dropped and the primitive said. Steel pipes are left as
// they were (their behaviour predates the ductile-iron family).
void DropDuctileInsideSteel(AutoModel& model) {
  std::vector<bool> drop(model.features.size(), false);
  std::set<std::pair<std::uint32_t, std::uint32_t>> dropped_sources;
  for (std::size_t i = 0; i < model.features.size(); ++i)
    for (const Feature& m : model.features)
      if (!drop[i] && DuctileInsideSteel(model.features[i], m)) {
        drop[i] = true;
        for (const FeatureSource& source : model.features[i].sources)
          if (dropped_sources.insert({source.scan_id, source.primitive_label}).second) {
            --model.counts.primitives_used;
            ++model.counts.primitives_unexplained;
            model.unexplained.push_back({source.scan_id, source.primitive_label, "cylinder",
                                         "the diameter of " + model.features[i].standard.standard +
                                             " " + model.features[i].standard.size +
                                             " but inside steel member " + m.standard.size +
                                             ": the member's faces"});
          }
        --model.counts.pipes;
      }
  for (std::size_t i = 0; i < model.features.size(); ++i) {
    const Feature& f = model.features[i];
    if (drop[i] || f.sources.size() != 1 || !std::holds_alternative<FlangeFeature>(f.geometry))
      continue;
    if (dropped_sources.count({f.sources[0].scan_id, f.sources[0].primitive_label})) {
      drop[i] = true;  // a rim found in the points about the pipe (it names the pipe's source)
      --model.counts.flanges;
      if (model.counts.rims_found > 0) --model.counts.rims_found;
    }
  }
  std::vector<std::size_t> new_index(model.features.size());
  std::vector<Feature> kept;
  for (std::size_t i = 0; i < model.features.size(); ++i) {
    new_index[i] = kept.size();
    if (!drop[i]) kept.push_back(std::move(model.features[i]));
  }
  for (AmbiguousSize& a : model.ambiguous)  // ids are indices + 1 (never a ductile pipe's)
    a.feature = new_index[a.feature - 1] + 1;
  model.features = std::move(kept);
}

AutoModel ModelPipingAutomatically(std::span<const ModelInputPrimitive> primitives,
                                   const StandardsCatalogue& catalogue,
                                   const AutoModelOptions& options, const PointsInBox& points,
                                   const FlaggedPointsInBox& steel_points) {
  AutoModel model;
  Classified classified = Classify(primitives, catalogue, options, points, model);
  model.counts.primitives_used += classified.pipes.size();
  std::vector<Segment> segments = MergeRuns(classified, catalogue, options);
  std::deque<ModelInputPrimitive> found;  // branches found in the points (stable addresses)
  if (points && SearchBranches(segments, catalogue, options, points, found, classified, model))
    segments = MergeRuns(classified, catalogue, options);
  if (points && SearchElbowLegs(segments, catalogue, options, points, found, classified, model))
    segments = MergeRuns(classified, catalogue, options);
  if (points) SearchRims(segments, catalogue, options, points, classified, model);
  DecideFamilies(classified, catalogue, options, segments);
  std::vector<Feature> fittings;
  std::vector<FreeFace> free_faces;
  PlaceFlanges(classified, catalogue, options, points, segments, fittings, free_faces, model);
  ApplyJoints(FindJoints(segments, catalogue, options), catalogue, options, points, free_faces,
              segments, fittings, model);
  if (points) {
    ExtendOpenEnds(segments, catalogue, options, points, free_faces, model);
    PairsInHiddenStretches(catalogue, options, points, segments, fittings, model);
    PairsInGaps(catalogue, options, points, segments, fittings, model);
  }
  for (const Segment& s : segments) {
    if (s.Length() < 0.001) continue;
    if (!s.ambiguous_with.empty())  // its id, given below, is its index + 1
      model.ambiguous.push_back({model.features.size() + 1, s.size.name, s.ambiguous_with});
    model.features.push_back(PipeFeatureOf(s));
    ++model.counts.pipes;
  }
  for (Feature& f : fittings)
    model.features.push_back(std::move(f));
  model.counts.round_bars = classified.round_bars.size();
  for (Feature& f : classified.round_bars)
    model.features.push_back(std::move(f));
  if (points && options.steel) {
    SteelSearchResult steel =
        steel_points ? FindSteelMembers(primitives, catalogue, options.steel_search, steel_points)
                     : FindSteelMembers(primitives, catalogue, options.steel_search, points);
    model.counts.steel = steel.members.size();
    model.counts.steel_flagged = steel.flagged_left_out;
    for (Feature& f : steel.members)
      model.features.push_back(std::move(f));
    if (!steel.members.empty()) DropDuctileInsideSteel(model);
  }
  for (std::size_t i = 0; i < model.features.size(); ++i) {
    Feature& f = model.features[i];
    f.id = i + 1;
    f.name = std::string(FeatureTypeName(f.geometry)) + " " + f.standard.size + " #" +
             std::to_string(f.id);
  }
  ConnectMeetingPorts(model.features, 1e-5);
  return model;
}

}  // namespace asbuilt
