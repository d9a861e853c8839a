#include "algorithms/model/construct/steel_repeat.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <tuple>

#include "algorithms/model/construct/section_fit.hpp"
#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

constexpr double kDegree = std::numbers::pi / 180;

V Mid(const SteelFeature& s) {
  return 0.5 * (E(s.start) + E(s.end));
}

V Axis(const SteelFeature& s) {
  return (E(s.end) - E(s.start)).normalized();
}

// The frame's pitch: shifts across the axis between found members of one section and direction.
std::vector<V> Shifts(std::span<const Feature> members, const SteelRepeatOptions& options) {
  std::vector<V> shifts;
  auto add = [&](const V& v) {
    for (const V& s : shifts)
      if ((s - v).norm() < options.merge) return;
    shifts.push_back(v);
  };
  for (std::size_t i = 0; i < members.size(); ++i)
    for (std::size_t k = i + 1; k < members.size(); ++k) {
      const auto& a = std::get<SteelFeature>(members[i].geometry);
      const auto& b = std::get<SteelFeature>(members[k].geometry);
      if (a.kind == SectionKind::kBar || members[i].standard.size != members[k].standard.size)
        continue;
      const V d = Axis(a);
      if (std::abs(d.dot(Axis(b))) < std::cos(kDegree)) continue;
      const V w = Mid(b) - Mid(a), across = w - d * d.dot(w);
      if (across.norm() < options.min_shift) continue;
      add(across);
      add(-across);
    }
  return shifts;
}

// Whether a member of `members` already stands where `bar` would (parallel, its midpoint on the
// member's line within the section, inside its extent).
bool Occupied(const SteelFeature& bar, std::span<const Feature> members) {
  const V mid = Mid(bar), d = Axis(bar);
  for (const Feature& f : members) {
    const auto& m = std::get<SteelFeature>(f.geometry);
    const V a = E(m.start), e = Axis(m);
    if (std::abs(d.dot(e)) < std::cos(2 * kDegree)) continue;
    const double t = (mid - a).dot(e), length = (E(m.end) - a).norm();
    const V off = mid - a - t * e;
    if (off.norm() < std::max(bar.depth, bar.width) && t > 0 && t < length) return true;
  }
  return false;
}

struct Copy {
  SteelFeature bar;
  std::vector<FeatureSource> sources;  // the scans of the points on its outline
};

// The copy `bar` tested against the points (the header's rule): the member found, or nullopt.
std::optional<Copy> Test(const SteelFeature& bar, const SteelRepeatOptions& options,
                         const FlaggedPointsInBox& points, std::uint64_t& flagged) {
  const V a = E(bar.start), d = Axis(bar), up = E(bar.up).normalized(), side = d.cross(up);
  const double length = (E(bar.end) - a).norm(), reach = options.end_reach;
  const double half = 0.5 * std::max(bar.depth, bar.width) + options.refine + options.beside;
  V lo = V::Constant(1e300), hi = V::Constant(-1e300);
  for (int c = 0; c < 8; ++c) {
    const V p = a + (c & 1 ? length + reach : -reach) * d + (c & 2 ? half : -half) * side +
                (c & 4 ? half : -half) * up;
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  struct Local {
    double t, s, u;
    std::uint32_t scan;
  };
  std::vector<Local> near;
  const FlaggedPoints found = points(A(lo), A(hi));
  for (std::size_t i = 0; i < found.points.size(); ++i) {
    if (!found.flags.empty() && found.flags[i] != 0) {  // mixed pixels: not the bar's
      ++flagged;
      continue;
    }
    const V w = E(found.points[i]) - a;
    const Local l{w.dot(d), w.dot(side), w.dot(up), found.scans.empty() ? 0 : found.scans[i]};
    if (l.t >= -reach && l.t <= length + reach && std::abs(l.s) <= half && std::abs(l.u) <= half)
      near.push_back(l);
  }
  if (near.size() < options.min_points) return std::nullopt;
  const std::vector<Point2> outline =
      SteelSectionOutline(bar.kind, bar.depth, bar.width, bar.web_thickness, bar.flange_thickness);
  auto distance = [&](const Local& l, double ds, double du) {
    return SignedOutlineDistance(outline, {l.s - ds, l.u - du});
  };
  // Placed across where the points lie on the outline best (the truncated quadratic of
  // section_fit.hpp: a count of points within the band would not centre the bar in it).
  double best_s = 0, best_u = 0, best = 0;
  const int steps = static_cast<int>(std::lround(options.refine / options.refine_step));
  for (int i = -steps; i <= steps; ++i)
    for (int k = -steps; k <= steps; ++k) {
      const double ds = i * options.refine_step, du = k * options.refine_step;
      double score = 0;
      for (const Local& l : near) {
        const double r = distance(l, ds, du) / options.tolerance;
        if (std::abs(r) <= 1) score += 1 - r * r;
      }
      if (score > best) std::tie(best, best_s, best_u) = std::tuple(score, ds, du);
    }
  const int bins = static_cast<int>((length + 2 * reach) / options.bin) + 1;
  std::vector<std::uint32_t> on(bins, 0), off(bins, 0);
  std::vector<double> first(bins, 1e300), last(bins, -1e300);
  for (const Local& l : near) {
    const int b = std::clamp(static_cast<int>((l.t + reach) / options.bin), 0, bins - 1);
    const double dist = distance(l, best_s, best_u);
    if (std::abs(dist) > options.tolerance) {  // inside the steel, or beside it (a wall there)
      ++off[b];
      continue;
    }
    ++on[b];
    first[b] = std::min(first[b], l.t);
    last[b] = std::max(last[b], l.t);
  }
  double from = 1e300, to = -1e300, covered = 0;
  std::uint64_t total = 0;
  for (int b = 0; b < bins; ++b) {
    if (on[b] < options.min_bin_points || on[b] < 2 * off[b]) continue;
    from = std::min(from, first[b]);
    to = std::max(to, last[b]);
    total += on[b];
    const double b0 = b * options.bin - reach;
    covered += std::max(0.0, std::min(b0 + options.bin, length) - std::max(b0, 0.0));
  }
  if (total < options.min_points || covered < options.min_cover * length) return std::nullopt;
  Copy out{bar, {}};
  const V centre = a + best_s * side + best_u * up;
  out.bar.start = A(centre + from * d);
  out.bar.end = A(centre + to * d);
  if (found.scans.empty()) return out;
  // Its sources: each scan's points on the outline within the copy's extent (no primitive: the
  // copy was placed by points, not by a detected surface).
  for (const Local& l : near) {
    if (l.t < from || l.t > to || std::abs(distance(l, best_s, best_u)) > options.tolerance)
      continue;
    auto it = std::find_if(out.sources.begin(), out.sources.end(),
                           [&](const FeatureSource& s) { return s.scan_id == l.scan; });
    if (it == out.sources.end()) it = out.sources.insert(out.sources.end(), {l.scan, 0, 0});
    ++it->points;
  }
  std::sort(out.sources.begin(), out.sources.end(),
            [](const FeatureSource& x, const FeatureSource& y) { return x.scan_id < y.scan_id; });
  return out;
}

}  // namespace

SteelRepeatResult FindRepeatedBars(std::span<const Feature> members,
                                   const SteelRepeatOptions& options, const PointsInBox& points) {
  if (!points) return {};
  return FindRepeatedBars(members, options, [&points](const Vec3& min, const Vec3& max) {
    return FlaggedPoints{points(min, max), {}, {}};
  });
}

SteelRepeatResult FindRepeatedBars(std::span<const Feature> members,
                                   const SteelRepeatOptions& options,
                                   const FlaggedPointsInBox& points) {
  SteelRepeatResult result;
  if (!points) return result;
  const std::vector<V> shifts = Shifts(members, options);
  std::vector<Feature> known(members.begin(), members.end());
  for (const Feature& source : members) {
    const auto& bar = std::get<SteelFeature>(source.geometry);
    if (bar.kind != SectionKind::kBar) continue;
    for (const V& shift : shifts) {
      SteelFeature copy = bar;
      copy.start = A(E(bar.start) + shift);
      copy.end = A(E(bar.end) + shift);
      if (Occupied(copy, known)) continue;
      ++result.hypotheses;
      const auto found = Test(copy, options, points, result.flagged_left_out);
      if (!found) continue;
      Feature f;
      f.geometry = found->bar;
      f.standard = source.standard;
      f.sources = found->sources;
      known.push_back(f);
      result.members.push_back(std::move(f));
    }
  }
  return result;
}

}  // namespace asbuilt
