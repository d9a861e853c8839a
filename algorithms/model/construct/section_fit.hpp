// The standard steel section that explains a member's cross-section profile: the points seen on
// the member projected onto the plane across its axis, fitted by the catalogue's outlines (JIS G
// 3192 and ASTM A6 H-sections, channels, equal angles, JIS G 3191 square bars;
// algorithms/standards.hpp).
//
// Owns: the section outlines in feature.hpp's convention (about the bounding rectangle's centre,
// in (side, up)), and the template fit. Each catalogue section in each orientation (up along ±s
// or ±r; an H's two are its four) is placed with its bounding rectangle on a corner of the
// profile's (its 1–99 % quantiles): a station sees a member from one side, so the far corner is
// where its data stops, not where the steel does. A placement is scored by a truncated quadratic
// on each point's distance to the outline (1 − (d/τ)² within τ, 0 beyond) less a penalty for
// points inside the steel deeper than τ (no beam passes through steel); each section and
// orientation keeps its best corner, all are refined in 2 mm steps and the best few in 1 mm
// (a noisy face puts a corner a few mm off, which at τ would rank the right section below wrong
// ones before refinement). Why a template rather than measured H × B: from one side the far flange
// or the far edge is not seen, and sizes of the two standards differ by 3–7 mm (H 300×300 against
// W12x65), which the outline tells apart where a bounding box alone does not.
// A section is only tried when the profile spans `min_extent_fraction` of it both ways (the
// depth of a beam seen only on its underside is unknown: no size is claimed) and exceeds it by
// no more than `span_slack`; a bar or an angle only when the profile spans its side (less 2τ)
// one way (a face of either seen at all is seen whole: a bar seen on two faces is an L of
// points, which an angle with longer legs or a larger bar on its corner fits as well).
// Complexity: O(sections × placements × points × outline edges).
// Thread-safety: pure functions.
#pragma once

#include <array>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "algorithms/standards.hpp"
#include "storage/feature.hpp"

namespace asbuilt {

using Point2 = std::array<double, 2>;

// The closed outline of a section of `kind` in (side, up) about its bounding rectangle's centre,
// counter-clockwise (make_solid sweeps the same outline; feature.hpp: a channel and an angle open
// towards −side).
std::vector<Point2> SteelSectionOutline(SectionKind kind, double depth, double width,
                                        double web_thickness, double flange_thickness);

SectionKind KindOf(SectionShape shape);

struct SectionFitOptions {
  double tolerance = 0.003;  // τ, metres
  // A section is tried when the profile's 1–99 % quantile span exceeds it by no more than this:
  // the quantiles of two opposite faces lie beyond the steel by their noise and the mixed pixels
  // at their edges (σ = 1.3 mm at 8 m on the simulator's scanner; 2τ refused H 300×300 columns
  // seen from both sides, 308 mm apart).
  double span_slack = 0.012;
  double min_extent_fraction = 0.6;
  double inside_penalty = 2;  // a point inside the steel costs this many explained ones
  int refined = 10;           // candidates refined in 1 mm steps after the 2 mm pass
  int refine_steps = 6;       // ± this many millimetres each way
  // Sections within this of the best score are a near tie the frame's other members break
  // (BreakNearTie; steel_search.hpp).
  double tie_margin = 0.02;
};

struct SectionFit {
  SteelSection section;
  Point2 up{1, 0};       // the section's up in (s, r), unit
  Point2 centre{0, 0};   // its bounding rectangle's centre in (s, r)
  double score = 0;      // per point: the quadratic's mean less the penalty
  double explained = 0;  // fraction of the points within τ of the outline
  double inside = 0;     // fraction inside the steel deeper than τ
};

// The best-scoring section for the profile (points (s, r) in metres, s and r a right-handed
// frame across the member's axis: the section's side is up turned +90°, (−up_r, up_s)), or
// nullopt when no section spans it (too large, or too little of any seen).
std::optional<SectionFit> FitSection(std::span<const Point2> profile,
                                     const StandardsCatalogue& catalogue,
                                     const SectionFitOptions& options);

// The candidates refined in 1 mm steps (the best `refined` of every section and orientation
// tried), best first, a section once at its best orientation and placement: FitSection is the
// front, the runners-up are what a frame's other members may break a near tie with
// (steel_search.hpp). Empty when no section spans the profile.
std::vector<SectionFit> RankSections(std::span<const Point2> profile,
                                     const StandardsCatalogue& catalogue,
                                     const SectionFitOptions& options);

// A frame's members are of few sections (a bent's columns, the beams along one line), and where
// a profile leaves two within a few hundredths of a point's score apart (a beam seen from below
// beside a station: H 250×250 against W10x49 by 0.0065 on the noisy rack), the member's frame-mates
// know better: of the sections scoring within `margin` of the best, the one the mates' votes
// (a section's designation and a weight each) favour most is taken, the best kept on a draw or
// where no mate voted for another. Returns the index into `ranked` (0 when it is empty).
struct SectionVote {
  std::string designation;
  double weight = 0;
};
std::size_t BreakNearTie(std::span<const SectionFit> ranked, std::span<const SectionVote> mates,
                         double margin);

// `fit` as placed, scored on the profile by FitSection's rule (its score, explained and inside).
SectionFit ScorePlacement(std::span<const Point2> profile, SectionFit fit,
                          const SectionFitOptions& options);

// The distance from p to the closed outline's boundary, negative inside it.
double SignedOutlineDistance(std::span<const Point2> outline, const Point2& p);

// The fitted section's outline placed in (s, r).
std::vector<Point2> PlacedOutline(const SectionFit& fit);

}  // namespace asbuilt
