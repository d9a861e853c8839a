// Registration of matched infinite lines (seed 001 §4.3.3 eqs 4.3–4.10, after Kamgar-Parsi and
// Kamgar-Parsi, "Algorithms for matching 3D line sets", PAMI 2004).
//
// Owns: the alternating solution. Each source line X_n = (x_n, ŷ_n, l) is a virtual segment of
// length l centred at x_n + s_n·ŷ_n; each target line A_n = (a_n, b̂_n) one centred at a_n. With
// the s_n fixed, R and t minimise the segments' integrated squared distance in closed form (S of
// eq 4.7 → Q of eq 4.8 → R of eq 4.9 → t of eq 4.10); with R and t fixed, each s_n slides its
// segment to the nearest place (eq 4.6). From s_n = 0 the two steps alternate until no s_n moves.
//
// The direction sign of a match: a line has no direction, so a target line's b̂_n may point
// against the source's ŷ_n; eq 4.5's direction term l³(1 − b̂ᵀRŷ)/6 would then pull R half a
// turn away. The sign σ_n (b̂_n → σ_n·b̂_n) is decided per match from a starting rotation,
// σ_n = sign(b̂_nᵀ·R₀·ŷ_n), and kept for the run. R₀ is the caller's initial transform when given;
// otherwise the four rotations taking the most nearly perpendicular pair of matched source lines
// onto their targets with either sign each are all run (two sign patterns for parallel lines) and
// the one with the smallest residual is kept.
//
// The result's residuals are the RMS distances from each transformed source segment (start..end;
// the unit segment from its point where a line has none) to its target line; residual_rms is
// their RMS. Degenerate sets are flagged, not
// solved silently: fewer than two matches is an error; matched lines all parallel (a corridor)
// leave the translation along them undetermined — the result carries a warning and its
// information matrix is zero along that direction; a match that stays far off (over
// `max_line_residual`) is named in a warning (a wrong match).
// Work: O(matches) per iteration, 4 runs at most.
// Thread-safety: pure functions.
#pragma once

#include <optional>
#include <span>

#include "algorithms/registration/registration_types.hpp"

namespace asbuilt {

struct LineRegistrationOptions {
  double virtual_length = 10;  // l of eqs 4.5–4.7, metres, in [0.001, 100] as the seed sets it
  int max_iterations = 500;
  double tolerance = 1e-9;  // metres: converged when no s_n moves by more than this
  // Decides the direction signs (and nothing else: the iteration starts from s_n = 0).
  std::optional<RigidTransform> initial;
  double parallel_degrees = 2;      // source lines within this of one direction count as parallel
  double max_line_residual = 0.05;  // metres: a match further off is named in a warning
};

// Registers `source` onto `target` by `matches` (indices into the two lists): method "lines".
// kInvalidArgument for fewer than two matches, an index out of range (naming the match), a line
// with a zero or non-finite direction, or l outside [0.001, 100].
Result<PairRegistration> RegisterLines(std::span<const PlaneLine> source,
                                       std::span<const PlaneLine> target,
                                       std::span<const LineMatch> matches,
                                       const LineRegistrationOptions& options = {});

// The RMS distance from `source` (its segment moved by `transform`) to the infinite `target`
// line: the residual of one match.
double LineResidual(const RigidTransform& transform, const PlaneLine& source,
                    const PlaneLine& target);

}  // namespace asbuilt
