#include "algorithms/registration/line_matching.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "algorithms/registration/absolute_orientation.hpp"
#include "algorithms/registration/fixed_text.hpp"
#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using V = Eigen::Vector3d;

constexpr double kDegree = std::numbers::pi / 180;

struct Line {
  V p, d, mid;  // point nearest the origin, unit direction, segment midpoint
  double length = 0;
  std::uint32_t index = 0;  // in the caller's list
};

struct Plane {
  V n;
  double offset = 0;
};

// The lines sorted longest first, at most `cap` of them.
std::vector<Line> Longest(std::span<const PlaneLine> lines, std::size_t cap) {
  std::vector<Line> out;
  for (std::uint32_t k = 0; k < lines.size(); ++k) {
    const V d = E(lines[k].direction);
    if (!(d.norm() > 1e-9) || !d.allFinite()) continue;
    Line line;
    line.d = d.normalized();
    line.p = E(lines[k].point) - E(lines[k].point).dot(line.d) * line.d;
    line.mid = 0.5 * (E(lines[k].start) + E(lines[k].end));
    line.length = (E(lines[k].end) - E(lines[k].start)).norm();
    if (line.length < 1e-12) line.mid = line.p;
    line.index = k;
    out.push_back(line);
  }
  std::stable_sort(out.begin(), out.end(),
                   [](const Line& a, const Line& b) { return a.length > b.length; });
  if (out.size() > cap) out.resize(cap);
  return out;
}

// The distinct directions (representatives at least `min_angle` degrees apart, longest first)
// among `lines`, at most `cap`.
std::size_t DirectionCount(const std::vector<Line>& lines, double min_angle, std::size_t cap) {
  const double parallel = std::cos(min_angle * kDegree);
  std::vector<V> directions;
  for (const Line& l : lines) {
    if (directions.size() >= cap) break;
    if (std::none_of(directions.begin(), directions.end(),
                     [&](const V& d) { return std::abs(d.dot(l.d)) > parallel; }))
      directions.push_back(l.d);
  }
  return directions.size();
}

// The lines hypotheses come from: the `cap` longest, unless they run in fewer than
// `min_hypothesis_directions` directions — a side whose longest lines all run one way while
// shorter ones cross them (a long hall's edges along it, its ends' across), where the longest
// alone give no pair to hypothesise from. Then the longest line of each direction (greedy in
// length order, directions `min_pair_angle_degrees` apart) comes first, up to half the cap, and
// the longest of the rest fill it.
std::vector<Line> HypothesisLines(std::span<const PlaneLine> lines, const LineMatchingOptions& o,
                                  std::size_t cap) {
  std::vector<Line> all = Longest(lines, lines.size());
  std::vector<Line> longest(all.begin(), all.begin() + std::min(all.size(), cap));
  if (DirectionCount(longest, o.min_pair_angle_degrees, o.min_hypothesis_directions) >=
      o.min_hypothesis_directions)
    return longest;
  const double parallel = std::cos(o.min_pair_angle_degrees * kDegree);
  std::vector<Line> out;
  std::vector<bool> taken(all.size(), false);
  for (std::size_t k = 0; k < all.size() && out.size() < cap / 2; ++k)
    if (std::none_of(out.begin(), out.end(),
                     [&](const Line& l) { return std::abs(l.d.dot(all[k].d)) > parallel; })) {
      out.push_back(all[k]);
      taken[k] = true;
    }
  for (std::size_t k = 0; k < all.size() && out.size() < cap; ++k)
    if (!taken[k]) out.push_back(all[k]);
  std::stable_sort(out.begin(), out.end(),
                   [](const Line& a, const Line& b) { return a.length > b.length; });
  return out;
}

// `cap` of `lines` taken in turn from each direction (representatives `min_pair_angle_degrees`
// apart, greedy from the longest; a line joins the representative it is most nearly parallel
// to), the longest first within each, then sorted longest first.
std::vector<Line> BalancedLines(std::span<const PlaneLine> lines, const LineMatchingOptions& o,
                                std::size_t cap) {
  const std::vector<Line> all = Longest(lines, lines.size());
  const double parallel = std::cos(o.min_pair_angle_degrees * kDegree);
  std::vector<V> directions;
  std::vector<std::vector<const Line*>> by_direction;
  for (const Line& l : all) {
    std::size_t best = directions.size();
    double best_cos = parallel;
    for (std::size_t k = 0; k < directions.size(); ++k)
      if (const double c = std::abs(directions[k].dot(l.d)); c > best_cos) {
        best_cos = c;
        best = k;
      }
    if (best == directions.size()) {
      directions.push_back(l.d);
      by_direction.emplace_back();
    }
    by_direction[best].push_back(&l);
  }
  // Lengths equal to the centimetre are ties, kept in the order given.
  for (auto& group : by_direction)
    std::stable_sort(group.begin(), group.end(), [](const Line* a, const Line* b) {
      const long la = std::lround(100 * a->length), lb = std::lround(100 * b->length);
      return la != lb ? la > lb : a->index < b->index;
    });
  std::vector<Line> out;
  for (std::size_t rank = 0; out.size() < std::min(cap, all.size()); ++rank)
    for (const auto& group : by_direction)
      if (rank < group.size() && out.size() < cap) out.push_back(*group[rank]);
  std::stable_sort(out.begin(), out.end(),
                   [](const Line& a, const Line& b) { return a.length > b.length; });
  return out;
}

std::vector<Plane> Planes(std::span<const SupportedPlane> planes, std::size_t cap) {
  std::vector<std::pair<std::uint64_t, Plane>> sorted;
  for (const SupportedPlane& p : planes)
    if (E(p.normal).norm() > 1e-9)
      sorted.push_back({p.points, {E(p.normal).normalized(), p.offset / E(p.normal).norm()}});
  std::stable_sort(sorted.begin(), sorted.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<Plane> out;
  for (std::size_t k = 0; k < sorted.size() && k < cap; ++k)
    out.push_back(sorted[k].second);
  return out;
}

// Two lines' invariants under rigid motion: the (unsigned) angle between them and their closest
// distance; with the midpoint of their common perpendicular, which a hypothesis maps across.
struct LinePair {
  std::uint32_t i = 0, j = 0;  // indices into the Longest() list
  double angle = 0;            // degrees, [0, 90]
  double signed_cos = 0;
  double distance = 0;
  V centre;
};

LinePair MakePair(const std::vector<Line>& lines, std::uint32_t i, std::uint32_t j) {
  const Line &a = lines[i], &b = lines[j];
  LinePair pair{i, j, 0, a.d.dot(b.d), 0, V::Zero()};
  pair.angle = std::acos(std::min(1.0, std::abs(pair.signed_cos))) / kDegree;
  const V w = a.p - b.p;
  const double c = pair.signed_cos, denom = 1 - c * c;
  const double sa = (c * b.d.dot(w) - a.d.dot(w)) / denom;
  const double sb = (b.d.dot(w) - c * a.d.dot(w)) / denom;
  const V pa = a.p + sa * a.d, pb = b.p + sb * b.d;
  pair.distance = (pa - pb).norm();
  pair.centre = 0.5 * (pa + pb);
  return pair;
}

std::vector<LinePair> Pairs(const std::vector<Line>& lines, double min_angle) {
  std::vector<LinePair> out;
  for (std::uint32_t i = 0; i < lines.size(); ++i)
    for (std::uint32_t j = i + 1; j < lines.size(); ++j)
      if (LinePair p = MakePair(lines, i, j); p.angle >= min_angle) out.push_back(p);
  return out;
}

// The motion taking source lines (a, b) with their pair onto target lines (c, σc·d, σd·...).
RigidTransform Solve(const Line& a, const Line& b, const LinePair& sp, const Line& c, const Line& d,
                     const LinePair& tp, double sign_c, double sign_d) {
  CrossCovariance s{};
  AddOuter(s, A(sign_c * c.d), A(a.d), 1);
  AddOuter(s, A(sign_d * d.d), A(b.d), 1);
  AddOuter(s, A((sign_c * c.d).cross(sign_d * d.d)), A(a.d.cross(b.d)), 1);
  RigidTransform t = RotationFromCrossCovariance(s).rotation;
  t.translation = A(tp.centre - E(Rotate(t, A(sp.centre))));
  return t;
}

struct Support {
  std::uint32_t lines = 0, planes = 0;
  double sum_sq = 0;  // of the agreeing lines' midpoint distances
  std::uint32_t total() const { return lines + planes; }
};

bool Better(const Support& a, const Support& b) {
  return a.total() != b.total() ? a.total() > b.total() : a.sum_sq < b.sum_sq;
}

struct Verifier {
  double cos_tol, dist_tol;

  // The agreeing lines (source index → nearest target index, each target once) and planes.
  Support Count(const RigidTransform& t, const std::vector<Line>& source,
                const std::vector<Line>& target, const std::vector<Plane>& source_planes,
                const std::vector<Plane>& target_planes, std::vector<LineMatch>* matches) const {
    Support support;
    std::map<std::uint32_t, std::pair<double, std::uint32_t>> claimed;  // target → (d², source)
    for (const Line& s : source) {
      const V d = E(Rotate(t, A(s.d))), mid = E(Apply(t, A(s.mid)));
      double best = dist_tol * dist_tol;
      const Line* nearest = nullptr;
      for (const Line& g : target) {
        if (std::abs(d.dot(g.d)) < cos_tol) continue;
        const V off = mid - g.p;
        const double d2 = (off - off.dot(g.d) * g.d).squaredNorm();
        if (d2 <= best) {
          best = d2;
          nearest = &g;
        }
      }
      if (nearest == nullptr) continue;
      auto [it, fresh] = claimed.try_emplace(nearest->index, best, s.index);
      if (!fresh && best < it->second.first) it->second = {best, s.index};
    }
    for (const auto& [target_index, claim] : claimed) {
      ++support.lines;
      support.sum_sq += claim.first;
      if (matches != nullptr) matches->push_back({claim.second, target_index});
    }
    for (const Plane& p : source_planes) {
      const V n = E(Rotate(t, A(p.n)));
      const double offset = p.offset - n.dot(E(t.translation));
      for (const Plane& g : target_planes) {
        const double c = n.dot(g.n);
        if (std::abs(c) >= cos_tol &&
            std::abs(offset - (c > 0 ? g.offset : -g.offset)) <= dist_tol) {
          ++support.planes;
          break;
        }
      }
    }
    if (matches != nullptr)
      std::sort(matches->begin(), matches->end(),
                [](const LineMatch& a, const LineMatch& b) { return a.source < b.source; });
    return support;
  }
};

struct Candidate {
  RigidTransform pose;
  Support support;
  std::uint32_t votes = 1;
};

// A verified pose's bin: its rotation vector and translation quantised.
std::array<long, 6> PoseKey(const RigidTransform& t, double angle_bin, double distance_bin) {
  const Eigen::Matrix3d r =
      Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(t.rotation.data());
  const Eigen::AngleAxisd aa(r);
  const V w = aa.angle() * aa.axis();
  std::array<long, 6> key{};
  for (int k = 0; k < 3; ++k) {
    key[k] = std::lround(w[k] / angle_bin);
    key[3 + k] = std::lround(t.translation[k] / distance_bin);
  }
  return key;
}

// Whether `pose` lies within the tilt limit and the prior's rotation and translation bounds.
bool WithinPrior(const RigidTransform& pose, const LineMatchingOptions& o) {
  if (TiltDegrees(pose) > o.max_tilt_degrees) return false;
  return !o.prior || (RotationErrorDegrees(pose, *o.prior) <= o.prior_degrees &&
                      TranslationError(pose, *o.prior) <= o.prior_translation);
}

struct Search {
  std::vector<Candidate> candidates;  // one per pose bin, most votes first
  std::uint64_t hypotheses = 0;
  bool capped = false;
};

// Calls `consider` with the motion of every compatible pair of pairs (both orders of the target
// pair, each direction sign the angle allows); false when it stopped at `max_hypotheses`.
template <typename Consider>
bool Enumerate(const std::vector<Line>& src, const std::vector<Line>& tgt,
               const LineMatchingOptions& o, std::uint64_t& hypotheses, Consider&& consider) {
  const std::vector<LinePair> source_pairs = Pairs(src, o.min_pair_angle_degrees);
  std::vector<LinePair> target_pairs = Pairs(tgt, o.min_pair_angle_degrees);
  std::sort(target_pairs.begin(), target_pairs.end(),
            [](const LinePair& a, const LinePair& b) { return a.angle < b.angle; });
  const double perpendicular = std::sin(o.angle_tolerance_degrees * kDegree);
  for (const LinePair& s : source_pairs) {
    auto it = std::lower_bound(target_pairs.begin(), target_pairs.end(),
                               s.angle - o.angle_tolerance_degrees,
                               [](const LinePair& p, double angle) { return p.angle < angle; });
    for (; it != target_pairs.end() && it->angle <= s.angle + o.angle_tolerance_degrees; ++it) {
      if (std::abs(it->distance - s.distance) > o.distance_tolerance) continue;
      for (int order = 0; order < 2; ++order) {
        const Line& c = tgt[order == 0 ? it->i : it->j];
        const Line& d = tgt[order == 0 ? it->j : it->i];
        for (double sign_c : {1.0, -1.0})
          for (double sign_d : {1.0, -1.0}) {
            // The angle decides σ_d given σ_c unless the lines are about perpendicular.
            if (std::abs(s.signed_cos) > perpendicular &&
                (s.signed_cos > 0) != (sign_c * sign_d * it->signed_cos > 0))
              continue;
            if (hypotheses >= o.max_hypotheses) return false;
            ++hypotheses;
            consider(Solve(src[s.i], src[s.j], s, c, d, *it, sign_c, sign_d));
          }
      }
    }
  }
  return true;
}

// The hypotheses binned by pose, then the bins with the most votes verified on the long lines.
// The true pose is given by every pair of correct matches, so it collects many votes; a wrong
// one few.
Search Hypothesise(const std::vector<Line>& src, const std::vector<Line>& tgt,
                   const std::vector<Plane>& sp, const std::vector<Plane>& tp,
                   const LineMatchingOptions& o, const Verifier& verifier) {
  std::map<std::array<long, 6>, std::size_t> bins;
  Search search;
  search.capped = !Enumerate(src, tgt, o, search.hypotheses, [&](const RigidTransform& pose) {
    // The translation bound comes after the slides (a pose a bay off slides onto the truth).
    if (TiltDegrees(pose) > o.max_tilt_degrees) return;
    if (o.prior && RotationErrorDegrees(pose, *o.prior) > o.prior_degrees) return;
    const auto key = PoseKey(pose, o.angle_tolerance_degrees * kDegree, 2 * o.distance_tolerance);
    auto [it, fresh] = bins.try_emplace(key, search.candidates.size());
    if (fresh)
      search.candidates.push_back({pose, {}, 1});
    else
      ++search.candidates[it->second].votes;
  });
  std::stable_sort(search.candidates.begin(), search.candidates.end(),
                   [](const Candidate& a, const Candidate& b) { return a.votes > b.votes; });
  if (search.candidates.size() > o.max_verified) search.candidates.resize(o.max_verified);
  for (Candidate& c : search.candidates)
    c.support = verifier.Count(c.pose, src, tgt, sp, tp, nullptr);
  return search;
}

// The distinct directions (within the angle tolerance) of the source lines agreeing under `t`,
// in the target frame.
std::vector<V> AgreeingDirections(const RigidTransform& t, std::span<const PlaneLine> source,
                                  const std::vector<Line>& src, const std::vector<Line>& tgt,
                                  const Verifier& verifier) {
  std::vector<LineMatch> matches;
  verifier.Count(t, src, tgt, {}, {}, &matches);
  std::vector<V> directions;
  for (const LineMatch& m : matches) {
    const V d = E(Rotate(t, source[m.source].direction)).normalized();
    const bool known = std::any_of(directions.begin(), directions.end(), [&](const V& e) {
      return std::abs(e.dot(d)) >= verifier.cos_tol;
    });
    if (!known) directions.push_back(d);
  }
  return directions;
}

// The slides of the strongest candidates (most support first): each moved along a direction of
// its agreeing lines by as much as brings a source plane onto a target plane whose normal agrees
// (|n · d| ≥ min_slide_cos, else the slide is ill-posed), binned with the candidates' pose bins
// so that no pose is verified twice, and verified on the long lines and large planes.
std::uint64_t AddSlides(std::span<const PlaneLine> source, const std::vector<Line>& src,
                        const std::vector<Line>& tgt, const std::vector<Plane>& sp,
                        const std::vector<Plane>& tp, const LineMatchingOptions& o,
                        const Verifier& verifier, std::vector<Candidate>& candidates) {
  const double angle_bin = o.angle_tolerance_degrees * kDegree;
  const double distance_bin = 2 * o.distance_tolerance;
  std::map<std::array<long, 6>, bool> seen;
  for (const Candidate& c : candidates)
    seen[PoseKey(c.pose, angle_bin, distance_bin)] = true;
  std::vector<Candidate> bases = candidates;
  const std::size_t base_count = std::min<std::size_t>(bases.size(), 24);
  std::partial_sort(
      bases.begin(), bases.begin() + base_count, bases.end(),
      [](const Candidate& a, const Candidate& b) { return Better(a.support, b.support); });
  std::uint64_t slides = 0;
  for (std::size_t b = 0; b < base_count; ++b) {
    const RigidTransform& base = bases[b].pose;
    for (const V& d : AgreeingDirections(base, source, src, tgt, verifier))
      for (const Plane& p : sp) {
        const V n = E(Rotate(base, A(p.n)));
        const double along = n.dot(d);
        if (std::abs(along) < o.min_slide_cos) continue;
        const double offset = p.offset - n.dot(E(base.translation));
        for (const Plane& g : tp) {
          const double c = n.dot(g.n);
          if (std::abs(c) < verifier.cos_tol) continue;
          const double lambda = (offset - (c > 0 ? g.offset : -g.offset)) / along;
          if (std::abs(lambda) <= o.distance_tolerance) continue;  // the base itself
          RigidTransform slid = base;
          slid.translation = A(E(base.translation) + lambda * d);
          if (!WithinPrior(slid, o)) continue;
          if (!seen.try_emplace(PoseKey(slid, angle_bin, distance_bin), true).second) continue;
          Candidate candidate{slid, verifier.Count(slid, src, tgt, sp, tp, nullptr), 0};
          candidates.push_back(candidate);
          ++slides;
        }
      }
  }
  return slides;
}

// Whether two poses are one (within 3 tolerances), as NoteAmbiguity tells them apart.
bool Near(const RigidTransform& a, const RigidTransform& b, const LineMatchingOptions& o) {
  return RotationErrorDegrees(a, b) <= 3 * o.angle_tolerance_degrees &&
         TranslationError(a, b) <= 3 * o.distance_tolerance;
}

// The best candidates of distinct poses (beyond 3 tolerances from every better one), at most
// `max_candidates`, from `ranked` (best first).
std::vector<LineCandidate> Distinct(const std::vector<Candidate>& ranked,
                                    const LineMatchingOptions& o) {
  std::vector<LineCandidate> out;
  for (const Candidate& c : ranked) {
    if (out.size() >= o.max_candidates) break;
    const bool near = std::any_of(out.begin(), out.end(), [&](const LineCandidate& k) {
      return Near(k.target_from_source, c.pose, o);
    });
    if (!near) out.push_back({c.pose, c.support.total(), c.votes, {}});
  }
  return out;
}

// The best pose bin of another pose (beyond 3 tolerances), and a warning when it is nearly as
// well supported as the best (`ranked` best first).
void NoteAmbiguity(const std::vector<Candidate>& ranked, const LineMatchingOptions& o,
                   LineMatching& out) {
  const Candidate& best = ranked[0];
  for (std::size_t k = 1; k < ranked.size(); ++k) {
    const double angle = RotationErrorDegrees(ranked[k].pose, best.pose);
    const double shift = TranslationError(ranked[k].pose, best.pose);
    if (angle <= 3 * o.angle_tolerance_degrees && shift <= 3 * o.distance_tolerance) continue;
    out.second_support = ranked[k].support.total();
    if (out.second_support >= o.ambiguity_ratio * out.support)
      out.warnings.push_back("ambiguous line matches: a pose " + Fixed(angle, 1) + "° and " +
                             Fixed(shift, 2) + " m from the best has " +
                             std::to_string(out.second_support) +
                             " agreeing lines and planes against the best's " +
                             std::to_string(out.support) + " (a symmetric scene?)");
    return;
  }
}

// Line registration on the agreeing lines from out.target_from_source, the agreeing lines
// gathered again under the refined pose, until they stay the same (3 rounds at most).
Status Refine(std::span<const PlaneLine> source, std::span<const PlaneLine> target,
              const std::vector<Line>& src, const std::vector<Line>& tgt,
              const std::vector<Plane>& sp, const std::vector<Plane>& tp, const Verifier& verifier,
              const LineMatchingOptions& o, LineMatching& out) {
  for (int round = 0; round < 3; ++round) {
    std::vector<LineMatch> matches;
    verifier.Count(out.target_from_source, src, tgt, sp, tp, &matches);
    const bool same = std::equal(matches.begin(), matches.end(), out.matches.begin(),
                                 out.matches.end(), [](const LineMatch& a, const LineMatch& b) {
                                   return a.source == b.source && a.target == b.target;
                                 });
    if (same || matches.size() < 2) break;
    out.matches = std::move(matches);
    LineRegistrationOptions refine = o.registration;
    refine.initial = out.target_from_source;
    ASBUILT_ASSIGN_OR_RETURN(const PairRegistration fit,
                             RegisterLines(source, target, out.matches, refine));
    // Lines gathered under a pose may include wrong ones (a damaged corner that lines up with a
    // model's edge) whose fit leaves the prior: the monument's best, 0.01° from the current
    // pose, came back a half turn off. Such a refinement is no refinement of this candidate.
    if (!WithinPrior(fit.target_from_source, o)) break;
    out.target_from_source = fit.target_from_source;
  }
  return Status::Ok();
}

}  // namespace

Result<LineMatching> MatchLines(std::span<const PlaneLine> source,
                                std::span<const PlaneLine> target,
                                std::span<const SupportedPlane> source_planes,
                                std::span<const SupportedPlane> target_planes,
                                const LineMatchingOptions& o) {
  const std::vector<Line> src = HypothesisLines(source, o, o.max_lines);
  const std::size_t target_cap = o.target_max_lines ? o.target_max_lines : o.max_lines;
  const std::vector<Line> tgt = o.balance_target_directions
                                    ? BalancedLines(target, o, target_cap)
                                    : HypothesisLines(target, o, target_cap);
  const std::vector<Line> src_all = Longest(source, o.max_verify_lines);
  const std::vector<Line> tgt_all = Longest(target, o.max_verify_lines);
  const std::vector<Plane> sp = Planes(source_planes, o.max_verify_lines);
  const std::vector<Plane> tp = Planes(target_planes, o.max_verify_lines);
  const std::vector<Plane> sp_large = Planes(source_planes, o.max_lines);
  const std::vector<Plane> tp_large = Planes(target_planes, o.max_lines);
  for (const auto* side : {&src, &tgt})
    if (Pairs(*side, o.min_pair_angle_degrees).empty())
      return Status::InvalidArgument(
          std::string("line matching: the ") + (side == &src ? "source" : "target") + "'s " +
          std::to_string(side->size()) + " lines have no pair more than " +
          Fixed(o.min_pair_angle_degrees, 0) +
          "° apart (all parallel: a corridor?); two non-parallel lines are needed");
  const Verifier verifier{std::cos(o.angle_tolerance_degrees * kDegree), o.distance_tolerance};
  Search search = Hypothesise(src, tgt, sp_large, tp_large, o, verifier);
  LineMatching out;
  for (const auto side : {source, target}) {
    const auto bad = std::count_if(side.begin(), side.end(), [](const PlaneLine& l) {
      return !(E(l.direction).norm() > 1e-9) || !E(l.direction).allFinite();
    });
    if (bad > 0)
      out.warnings.push_back(std::to_string(bad) + " " +
                             (side.data() == source.data() ? "source" : "target") +
                             " lines with a zero or non-finite direction left out");
  }
  out.hypotheses = search.hypotheses;
  out.verified = search.candidates.size();
  if (search.capped)
    out.warnings.push_back("line matching stopped at its cap of " +
                           std::to_string(search.hypotheses) + " hypotheses");
  std::vector<Candidate>& all = search.candidates;
  out.slides = AddSlides(source, src, tgt, sp_large, tp_large, o, verifier, all);
  std::erase_if(all, [&](const Candidate& c) { return !WithinPrior(c.pose, o); });
  // The strongest on the long lines, verified again on all lines and planes: the best 24, and
  // beyond them the best of other poses (near-duplicates of a strong pose fill the top 24 in a
  // periodic scene), so that `max_candidates` distinct poses reach the check beyond lines.
  std::stable_sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) {
    return Better(a.support, b.support);
  });
  std::vector<Candidate> strongest;
  std::size_t others = 0;
  for (const Candidate& c : all) {
    if (strongest.size() < 24) {
      strongest.push_back(c);
      continue;
    }
    if (others >= 2 * o.max_candidates) break;
    const bool near = std::any_of(strongest.begin(), strongest.end(),
                                  [&](const Candidate& k) { return Near(k.pose, c.pose, o); });
    if (near) continue;
    strongest.push_back(c);
    ++others;
  }
  all = std::move(strongest);
  for (Candidate& c : all)
    c.support = verifier.Count(c.pose, src_all, tgt_all, sp, tp, nullptr);
  std::sort(all.begin(), all.end(),
            [](const Candidate& a, const Candidate& b) { return Better(a.support, b.support); });
  if (all.empty() || all[0].support.lines < o.min_support)
    return Status::NotFound(
        "line matching: no hypothesis out of " + std::to_string(search.hypotheses) + " brings " +
        std::to_string(o.min_support) +
        " lines into agreement (best: " + std::to_string(all.empty() ? 0 : all[0].support.lines) +
        ")" + (search.capped ? "; it stopped at its cap of hypotheses" : "") +
        (o.max_tilt_degrees < 180
             ? "; poses tilted beyond " + std::to_string(std::lround(o.max_tilt_degrees)) +
                   " deg were ruled out"
             : ""));
  const Candidate& best = all[0];
  out.support = best.support.total();
  out.votes = best.votes;
  NoteAmbiguity(all, o, out);
  // Refine with every agreeing line, then gather them again under the refined pose.
  out.target_from_source = best.pose;
  out.candidates = Distinct(all, o);
  ASBUILT_RETURN_IF_ERROR(Refine(source, target, src_all, tgt_all, sp, tp, verifier, o, out));
  out.candidates[0].target_from_source = out.target_from_source;
  for (LineCandidate& c : out.candidates)
    verifier.Count(c.target_from_source, src_all, tgt_all, sp, tp, &c.matches);
  out.agreeing_planes =
      verifier.Count(out.target_from_source, src_all, tgt_all, sp, tp, nullptr).planes;
  const std::size_t smaller = std::min(src_all.size(), tgt_all.size());
  if (double(out.matches.size()) < o.min_overlap * double(smaller))
    out.warnings.push_back("only " + std::to_string(out.matches.size()) + " of " +
                           std::to_string(src_all.size()) + " source and " +
                           std::to_string(tgt_all.size()) +
                           " target lines agree: do the scans overlap?");
  return out;
}

Result<PairRegistration> RegisterLinesAutomatically(std::span<const PlaneLine> source,
                                                    std::span<const PlaneLine> target,
                                                    std::span<const SupportedPlane> source_planes,
                                                    std::span<const SupportedPlane> target_planes,
                                                    const LineMatchingOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(const LineMatching matching,
                           MatchLines(source, target, source_planes, target_planes, options));
  LineRegistrationOptions refine = options.registration;
  refine.initial = matching.target_from_source;
  ASBUILT_ASSIGN_OR_RETURN(PairRegistration out,
                           RegisterLines(source, target, matching.matches, refine));
  out.overlap = source.empty() ? 0 : double(matching.matches.size()) / double(source.size());
  out.warnings.insert(out.warnings.begin(), matching.warnings.begin(), matching.warnings.end());
  return out;
}

Result<std::vector<LineMatch>> ParseLineMatches(std::string_view json, const std::string& name,
                                                std::size_t source_lines,
                                                std::size_t target_lines) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(json.begin(), json.end());
  } catch (const nlohmann::json::parse_error& e) {
    return Status::BadInput(name + ": byte " + std::to_string(e.byte) + ": not JSON (" + e.what() +
                            ")");
  }
  if (doc.is_object() && doc.contains("matches")) doc = doc["matches"];
  if (!doc.is_array())
    return Status::BadInput(name + ": expected an array of {\"source\": i, \"target\": j}");
  std::vector<LineMatch> out;
  std::map<std::uint64_t, std::size_t> seen_source, seen_target;  // index → entry
  for (std::size_t k = 0; k < doc.size(); ++k) {
    const std::string where = name + ": entry " + std::to_string(k);
    const nlohmann::json& e = doc[k];
    std::uint64_t index[2];
    const char* keys[2] = {"source", "target"};
    const std::size_t counts[2] = {source_lines, target_lines};
    for (int side = 0; side < 2; ++side) {
      if (!e.is_object() || !e.contains(keys[side]) || !e[keys[side]].is_number_unsigned())
        return Status::BadInput(where + ": '" + keys[side] +
                                "' missing or not a non-negative integer");
      index[side] = e[keys[side]].get<std::uint64_t>();
      if (index[side] >= counts[side])
        return Status::BadInput(where + ": " + keys[side] + " line " + std::to_string(index[side]) +
                                " is out of range (the " + keys[side] + " has " +
                                std::to_string(counts[side]) + " lines)");
      auto& seen = side == 0 ? seen_source : seen_target;
      if (auto [it, fresh] = seen.try_emplace(index[side], k); !fresh)
        return Status::BadInput(where + ": " + keys[side] + " line " + std::to_string(index[side]) +
                                " is already matched by entry " + std::to_string(it->second));
    }
    out.push_back({static_cast<std::uint32_t>(index[0]), static_cast<std::uint32_t>(index[1])});
  }
  return out;
}

Result<std::vector<LineMatch>> ReadLineMatchesFile(const std::string& path,
                                                   std::size_t source_lines,
                                                   std::size_t target_lines) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::NotFound(path + ": cannot read the match file");
  std::stringstream text;
  text << in.rdbuf();
  return ParseLineMatches(text.str(), path, source_lines, target_lines);
}

}  // namespace asbuilt
