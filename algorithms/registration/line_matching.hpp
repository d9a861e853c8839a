// Matches between the lines of two clouds, found automatically or read from a file: what seed
// 001 §4.3.2 has an analyst pick by hand in Matlab, so that line registration needs no hand.
//
// Owns:
//   - MatchLines: hypothesise and verify. Two non-parallel lines fix a rigid motion, and the angle
//     between them and their closest distance do not change under one; so every pair of source
//     lines is set against every pair of target lines with the same angle and distance (within
//     tolerances), each hypothesis solved in closed form (the rotation taking the two directions
//     and their cross product onto the targets', for each direction sign that the angle allows;
//     the translation taking the midpoint of their common perpendicular onto the target's) and
//     verified by how many of all source lines and planes lie on a target line or plane after
//     the motion. The best is refined by line registration with all agreeing lines, and agreeing
//     lines gathered again with the refined pose. A second-best hypothesis of a different pose
//     with nearly the best support (a symmetric scene) is reported as a warning.
//     Slides: where the lines both scans share are all parallel (a hall's long wall edges, when
//     its far end walls are sampled too sparsely to give lines), no pair of them fixes the
//     translation along them, and the hypotheses that agree on them come from other lines (a
//     periodic scene's columns a bay off). Each strong hypothesis is therefore also slid along
//     the directions of its agreeing lines, by as much as brings a plane pair (normals within 60°
//     of that direction) into agreement, and the slid poses are verified like the others.
//     The best `max_candidates` distinct poses are returned, for a check beyond lines and planes
//     (ICP overlap, pair_register.hpp) where the support cannot tell a periodic scene's bays apart.
//   - ParseLineMatches / ReadLineMatchesFile: the JSON `[{"source": i, "target": j}, ...]` that
//     `asbuilt lines -o` writes, its indices checked.
// Bounded work: hypotheses come from the `max_lines` longest lines of each side (the longest of
// each direction first where those run in fewer than `min_hypothesis_directions`; a model's
// `target_max_lines` in turn from each direction where asked); at most
// `max_hypotheses` are solved, each binned by its pose (a vote); the `max_verified` bins with
// the most votes are verified on those lines and the `max_lines` largest planes, O(max_lines²)
// each, and the best 24 again on up to `max_verify_lines` lines and planes per side.
// Thread-safety: pure functions.
#pragma once

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "algorithms/registration/line_registration.hpp"
#include "algorithms/registration/registration_types.hpp"

namespace asbuilt {

struct LineMatchingOptions {
  std::size_t max_lines = 40;  // per side, longest first, for hypotheses
  // ... unless the longest run in fewer directions than this (min_pair_angle_degrees apart):
  // then the longest line of each direction first. 2: only where the longest alone would give
  // no pair to hypothesise from (all parallel), so every pose found before is found the same.
  std::size_t min_hypothesis_directions = 2;
  // The target's hypothesis lines, when it is a model of a whole site and the source one scan
  // of it: 0 takes max_lines. Balanced: taken in turn from each of its directions (longest first
  // in each, ties in the order given), so that a rack's hundreds of equal cross-beam lines and
  // its longest runs along it both offer the lines a scan sees of them.
  std::size_t target_max_lines = 0;
  bool balance_target_directions = false;
  std::size_t max_verify_lines = 400;   // per side, longest first, for verification
  double angle_tolerance_degrees = 2;   // pair angles; lines and planes agreeing
  double distance_tolerance = 0.05;     // metres: pair distances; lines and planes agreeing
  double min_pair_angle_degrees = 20;   // more nearly parallel pairs hypothesise nothing
  std::size_t max_hypotheses = 400000;  // solved
  std::size_t max_verified = 2000;      // pose bins verified, most votes first
  std::uint32_t min_support = 3;        // agreeing lines the best must reach
  double ambiguity_ratio = 0.85;        // second best ≥ this × best support → warning
  double min_overlap = 0.25;  // agreeing lines under this fraction of the smaller side → warning
  LineRegistrationOptions registration;  // the refinement (its `initial` is set here)
  // A rough pose known beforehand (the archive's poses): hypotheses whose rotation is more than
  // `prior_degrees` from it are no match. A symmetric scene (a hall turned by a half turn maps
  // onto itself) fits several poses; this tells them apart, as TargetRegistrationOptions' prior.
  std::optional<RigidTransform> prior;
  double prior_degrees = 90;
  // With a prior, hypotheses whose translation is farther than this from the prior's are no
  // match either (metres; infinity: any). A periodic scene (columns every bay) fits shifts by
  // whole bays; scans whose poses are known to metres tell them apart.
  double prior_translation = std::numeric_limits<double>::infinity();
  // Levelled scanners (a terrestrial scanner's compensator keeps its z axis vertical): poses
  // that tilt the source's z axis from the target's by more than this are no match, with or
  // without a prior — without one, a scene's horizontal lines fit the scan upside down as well.
  // 180: no limit (a handheld or tilted scanner).
  double max_tilt_degrees = 180;
  std::size_t max_candidates = 6;  // distinct poses returned (`candidates`), best first
  double min_slide_cos = 0.5;      // a plane fixes a slide when |n · direction| is at least this
};

// One distinct pose the matching found (before refinement, except the first).
struct LineCandidate {
  RigidTransform target_from_source;
  std::uint32_t support = 0;       // agreeing lines + planes, on all lines and planes
  std::uint32_t votes = 0;         // hypotheses in its bin (0: a slide)
  std::vector<LineMatch> matches;  // its agreeing lines
};

struct LineMatching {
  std::vector<LineMatch> matches;     // the agreeing lines under the refined pose
  RigidTransform target_from_source;  // the refined pose
  std::uint64_t hypotheses = 0;       // solved
  std::uint64_t verified = 0;         // pose bins verified
  std::uint32_t support = 0;          // agreeing lines + planes of the best hypothesis
  std::uint32_t second_support = 0;   // of the best hypothesis of another pose
  std::uint32_t votes = 0;            // hypotheses in the best pose's bin
  std::uint32_t agreeing_planes = 0;  // under the refined pose
  std::uint64_t slides = 0;           // slid poses verified
  // The best distinct poses (beyond 3 tolerances apart), best first; the first is the refined
  // `target_from_source`. At most `max_candidates`.
  std::vector<LineCandidate> candidates;
  std::vector<std::string> warnings;
};

// kInvalidArgument when either side has no pair of non-parallel lines (all parallel: a corridor),
// kNotFound when no hypothesis reaches `min_support` agreeing lines. Planes may be empty.
Result<LineMatching> MatchLines(std::span<const PlaneLine> source,
                                std::span<const PlaneLine> target,
                                std::span<const SupportedPlane> source_planes,
                                std::span<const SupportedPlane> target_planes,
                                const LineMatchingOptions& options = {});

// MatchLines, then RegisterLines on its matches from its pose; the matching's warnings (and its
// hypotheses) are kept in the result's warnings.
Result<PairRegistration> RegisterLinesAutomatically(std::span<const PlaneLine> source,
                                                    std::span<const PlaneLine> target,
                                                    std::span<const SupportedPlane> source_planes,
                                                    std::span<const SupportedPlane> target_planes,
                                                    const LineMatchingOptions& options = {});

// `[{"source": i, "target": j}, ...]` (or `{"matches": [...]}`); kBadInput naming `name`, the
// byte or entry and what is wrong: not JSON, an entry without non-negative integer indices, an
// index beyond the lines (counts given), a line matched twice.
Result<std::vector<LineMatch>> ParseLineMatches(std::string_view json, const std::string& name,
                                                std::size_t source_lines, std::size_t target_lines);
// The same for a file (kNotFound when it cannot be read).
Result<std::vector<LineMatch>> ReadLineMatchesFile(const std::string& path,
                                                   std::size_t source_lines,
                                                   std::size_t target_lines);

}  // namespace asbuilt
