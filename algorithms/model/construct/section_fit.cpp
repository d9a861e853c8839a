#include "algorithms/model/construct/section_fit.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace asbuilt {
namespace {

// The q-quantile of v (reordered).
double Quantile(std::vector<double>& v, double q) {
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * double(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

struct Placement {
  std::size_t section;
  Point2 up, centre;
  double score = 0, explained = 0, inside = 0;
};

// Scores a placement on the profile (the header's rule).
void Score(const SteelSection& section, const SectionFitOptions& options,
           std::span<const Point2> profile, Placement& p, double tau) {
  SectionFit fit{section, p.up, p.centre};
  const std::vector<Point2> outline = PlacedOutline(fit);
  double sum = 0;
  std::size_t explained = 0, inside = 0;
  for (const Point2& q : profile) {
    const double d = SignedOutlineDistance(outline, q);
    if (std::abs(d) <= tau) {
      ++explained;
      sum += 1 - (d / tau) * (d / tau);
    } else if (d < 0) {
      ++inside;
      sum -= options.inside_penalty;
    }
  }
  const double n = double(profile.size());
  p.score = sum / n;
  p.explained = double(explained) / n;
  p.inside = double(inside) / n;
}

}  // namespace

SectionKind KindOf(SectionShape shape) {
  switch (shape) {
    case SectionShape::kH:
      return SectionKind::kH;
    case SectionShape::kChannel:
      return SectionKind::kChannel;
    case SectionShape::kAngle:
      return SectionKind::kAngle;
    case SectionShape::kBar:
      return SectionKind::kBar;
    case SectionShape::kRound:
      return SectionKind::kRoundBar;
  }
  return SectionKind::kBar;
}

std::vector<Point2> SteelSectionOutline(SectionKind kind, double depth, double width, double tw,
                                        double tf) {
  const double b = width / 2, d = depth / 2;
  switch (kind) {
    case SectionKind::kH:
      return {{-b, -d},           {b, -d},      {b, -d + tf}, {tw / 2, -d + tf}, {tw / 2, d - tf},
              {b, d - tf},        {b, d},       {-b, d},      {-b, d - tf},      {-tw / 2, d - tf},
              {-tw / 2, -d + tf}, {-b, -d + tf}};
    case SectionKind::kChannel:  // web along +side, flanges reaching to −side
      return {{-b, -d},         {b, -d},           {b, d},       {-b, d}, {-b, d - tf},
              {b - tw, d - tf}, {b - tw, -d + tf}, {-b, -d + tf}};
    case SectionKind::kAngle:  // leg along up at +side, leg along side at −up
      return {{-b, -d}, {b, -d}, {b, d}, {b - tw, d}, {b - tw, -d + tf}, {-b, -d + tf}};
    case SectionKind::kBar:
      return {{-b, -d}, {b, -d}, {b, d}, {-b, d}};
    case SectionKind::kRoundBar: {  // a 48-gon through the circle (outlines drawn, distances)
      std::vector<Point2> circle;
      for (int k = 0; k < 48; ++k) {
        const double a = 2 * std::numbers::pi * k / 48;
        circle.push_back({d * std::cos(a), d * std::sin(a)});
      }
      return circle;
    }
  }
  return {};
}

double SignedOutlineDistance(std::span<const Point2> outline, const Point2& p) {
  double best = 1e300;
  bool inside = false;
  for (std::size_t i = 0, j = outline.size() - 1; i < outline.size(); j = i++) {
    const Point2& a = outline[j];
    const Point2& b = outline[i];
    const double ex = b[0] - a[0], ey = b[1] - a[1];
    const double wx = p[0] - a[0], wy = p[1] - a[1];
    const double t = std::clamp((wx * ex + wy * ey) / (ex * ex + ey * ey), 0.0, 1.0);
    const double dx = wx - t * ex, dy = wy - t * ey;
    best = std::min(best, dx * dx + dy * dy);
    if ((a[1] > p[1]) != (b[1] > p[1]) && p[0] < a[0] + (p[1] - a[1]) * ex / ey) inside = !inside;
  }
  return inside ? -std::sqrt(best) : std::sqrt(best);
}

std::vector<Point2> PlacedOutline(const SectionFit& fit) {
  const SteelSection& s = fit.section;
  std::vector<Point2> outline =
      SteelSectionOutline(KindOf(s.shape), s.depth, s.width, s.web_thickness, s.flange_thickness);
  const Point2 up = fit.up, side = {-up[1], up[0]};
  for (Point2& p : outline)
    p = {fit.centre[0] + p[0] * side[0] + p[1] * up[0],
         fit.centre[1] + p[0] * side[1] + p[1] * up[1]};
  return outline;
}

std::vector<SectionFit> RankSections(std::span<const Point2> profile,
                                     const StandardsCatalogue& catalogue,
                                     const SectionFitOptions& options) {
  if (profile.size() < 10) return {};
  std::vector<double> s, r;
  for (const Point2& p : profile) {
    s.push_back(p[0]);
    r.push_back(p[1]);
  }
  const double s_lo = Quantile(s, 0.01), s_hi = Quantile(s, 0.99);
  const double r_lo = Quantile(r, 0.01), r_hi = Quantile(r, 0.99);
  const double s_min = *std::min_element(s.begin(), s.end());
  const double s_max = *std::max_element(s.begin(), s.end());
  const double r_min = *std::min_element(r.begin(), r.end());
  const double r_max = *std::max_element(r.begin(), r.end());
  std::vector<Placement> placements;
  const Point2 ups[4] = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}};
  for (std::size_t k = 0; k < catalogue.sections.size(); ++k) {
    const SteelSection& section = catalogue.sections[k];
    // A round bar has no flat face, so no plane strip leads here: it is a detected cylinder
    // (round_bar.hpp).
    if (section.shape == SectionShape::kRound) continue;
    // A square bar is the same every way up; an H is the same turned over.
    const int orientations = section.shape == SectionShape::kBar ? 1
                             : section.shape == SectionShape::kH ? 2
                                                                 : 4;
    for (int o = 0; o < orientations; ++o) {
      const Point2 up = ups[o];
      // The bounding rectangle's extent along s and r.
      const double ext_s = up[0] != 0 ? section.depth : section.width;
      const double ext_r = up[0] != 0 ? section.width : section.depth;
      if (s_hi - s_lo > ext_s + options.span_slack || r_hi - r_lo > ext_r + options.span_slack)
        continue;
      if (s_hi - s_lo < options.min_extent_fraction * ext_s ||
          r_hi - r_lo < options.min_extent_fraction * ext_r)
        continue;
      // A bar's face or an angle's leg seen at all is seen across its whole side: a profile
      // narrower than that (by more than the noise at its two edges) is a smaller section's,
      // which a larger one placed on a corner would explain as well (a bar seen on two faces
      // is an L of points, which any angle with longer legs fits).
      if ((section.shape == SectionShape::kBar || section.shape == SectionShape::kAngle) &&
          std::max(s_hi - s_lo, r_hi - r_lo) <
              std::max(section.depth, section.width) - 2 * options.tolerance)
        continue;
      // On a corner of the quantiles' rectangle or of the extremes' (the outermost points may
      // be an edge's few, or a stray's). Each section and orientation keeps its best corner and
      // is refined: a corner is a few millimetres off where the faces are noisy, which at τ
      // ranks the right section below wrong ones before refinement places it (and one
      // section's corners would crowd out its neighbours').
      Placement best{k, up, {0, 0}};
      best.score = -1e300;
      for (const double s0 : {s_lo, s_min, s_hi - ext_s, s_max - ext_s})
        for (const double r0 : {r_lo, r_min, r_hi - ext_r, r_max - ext_r}) {
          Placement p{k, up, {s0 + 0.5 * ext_s, r0 + 0.5 * ext_r}};
          Score(section, options, profile, p, options.tolerance);
          if (p.score > best.score) best = p;
        }
      placements.push_back(best);
    }
  }
  if (placements.empty()) return {};
  // Refined in two passes: every candidate over ±refine_steps mm in 2 mm steps, then the best
  // `refined` in 1 mm steps about their best.
  auto refine = [&](Placement& p, int reach, int step) {
    const Point2 start = p.centre;
    Placement best = p;
    for (int i = -reach; i <= reach; i += step)
      for (int k = -reach; k <= reach; k += step) {
        Placement q = p;
        q.centre = {start[0] + 0.001 * i, start[1] + 0.001 * k};
        Score(catalogue.sections[p.section], options, profile, q, options.tolerance);
        if (q.score > best.score) best = q;
      }
    p = best;
  };
  for (Placement& p : placements) {
    Score(catalogue.sections[p.section], options, profile, p, options.tolerance);
    refine(p, options.refine_steps, 2);
  }
  std::sort(placements.begin(), placements.end(),
            [](const Placement& a, const Placement& b) { return a.score > b.score; });
  placements.resize(std::min<std::size_t>(placements.size(), options.refined));
  for (Placement& p : placements)
    refine(p, 1, 1);
  // Best first; a section once, at its best orientation (the rest are re-ranked by the 2 mm pass
  // only: below the refined ten, they are no near tie).
  std::stable_sort(placements.begin(), placements.end(),
                   [](const Placement& a, const Placement& b) { return a.score > b.score; });
  std::vector<SectionFit> out;
  std::vector<std::size_t> seen;
  for (const Placement& p : placements) {
    if (std::find(seen.begin(), seen.end(), p.section) != seen.end()) continue;
    seen.push_back(p.section);
    out.push_back({catalogue.sections[p.section], p.up, p.centre, p.score, p.explained, p.inside});
  }
  return out;
}

std::optional<SectionFit> FitSection(std::span<const Point2> profile,
                                     const StandardsCatalogue& catalogue,
                                     const SectionFitOptions& options) {
  std::vector<SectionFit> ranked = RankSections(profile, catalogue, options);
  if (ranked.empty()) return std::nullopt;
  return ranked.front();
}

SectionFit ScorePlacement(std::span<const Point2> profile, SectionFit fit,
                          const SectionFitOptions& options) {
  if (profile.empty()) return fit;
  Placement p{0, fit.up, fit.centre};
  Score(fit.section, options, profile, p, options.tolerance);
  fit.score = p.score;
  fit.explained = p.explained;
  fit.inside = p.inside;
  return fit;
}

std::size_t BreakNearTie(std::span<const SectionFit> ranked, std::span<const SectionVote> mates,
                         double margin) {
  std::size_t chosen = 0;
  double chosen_votes = 0;
  for (std::size_t k = 0; k < ranked.size(); ++k) {
    if (ranked.front().score - ranked[k].score > margin) continue;
    double votes = 0;
    for (const SectionVote& v : mates)
      if (v.designation == ranked[k].section.designation) votes += v.weight;
    if (k == 0 || votes > chosen_votes) chosen = k, chosen_votes = votes;
  }
  return chosen;
}

}  // namespace asbuilt
