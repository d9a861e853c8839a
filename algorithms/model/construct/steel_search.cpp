#include "algorithms/model/construct/steel_search.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <bit>
#include <cmath>
#include <deque>
#include <numbers>

#include "algorithms/model/construct/steel_frame.hpp"
#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::A;
using model_geometry::E;
using model_geometry::V;

constexpr double kDegree = std::numbers::pi / 180;

struct Direction {
  V d;
  double weight = 0;
};

// A direction up to sign: its largest component positive.
V Canonical(V d) {
  int k = 0;
  d.cwiseAbs().maxCoeff(&k);
  return d[k] < 0 ? V(-d) : d;
}

// Step 1: cross products of perpendicular planes' normals, clustered within 1°.
std::vector<Direction> MemberDirections(std::span<const ModelInputPrimitive> planes,
                                        const SteelSearchOptions& options) {
  std::vector<Direction> clusters;
  for (std::size_t i = 0; i < planes.size(); ++i)
    for (std::size_t k = i + 1; k < planes.size(); ++k) {
      const V ni = E(planes[i].surface.normal), nk = E(planes[k].surface.normal);
      if (std::abs(ni.dot(nk)) > std::sin(2 * kDegree)) continue;
      const V d = Canonical(ni.cross(nk).normalized());
      const double w = double(std::min(planes[i].points, planes[k].points));
      auto it = std::find_if(clusters.begin(), clusters.end(), [&](const Direction& c) {
        return std::abs(c.d.normalized().dot(d)) > std::cos(kDegree);
      });
      if (it == clusters.end()) {
        clusters.push_back({d * w, w});
      } else {
        it->d += (it->d.dot(d) < 0 ? -w : w) * d;
        it->weight += w;
      }
    }
  std::vector<Direction> out;
  for (const Direction& c : clusters)
    if (c.weight >= double(options.min_points)) out.push_back({c.d.normalized(), c.weight});
  return out;
}

// A face of a member: on the plane n·p + offset = 0, along `axis`, across it from r0 to r1
// (along m = axis × n), along it from t0 to t1 (from the origin).
struct Strip {
  V n, axis, m;
  double offset = 0, r0 = 0, r1 = 0, t0 = 0, t1 = 0;
  std::size_t primitive = 0;
  std::uint64_t points = 0;
};

double Quantile(std::vector<double> v, double q) {
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * double(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

// Step 2: the strips of one piece's points (on its plane) along one direction.
void StripsAlong(const std::vector<V>& on_plane, const V& n, double offset, const V& axis,
                 std::size_t primitive, const SteelSearchOptions& options,
                 std::vector<Strip>& strips) {
  const V m = axis.cross(n).normalized();
  double lo = 1e300, hi = -1e300;
  for (const V& p : on_plane) {
    lo = std::min(lo, p.dot(m));
    hi = std::max(hi, p.dot(m));
  }
  const double bin = options.cell;
  const std::size_t bins = static_cast<std::size_t>((hi - lo) / bin) + 1;
  std::vector<std::vector<double>> along(bins);  // t of each bin's points
  for (const V& p : on_plane)
    along[std::min(bins - 1, static_cast<std::size_t>((p.dot(m) - lo) / bin))].push_back(
        p.dot(axis));
  for (std::size_t b = 0; b < bins;) {
    if (along[b].size() < 2) {
      ++b;
      continue;
    }
    std::size_t e = b;  // runs of occupied bins, one empty bin bridged
    while (e + 1 < bins && (along[e + 1].size() >= 2 || (e + 2 < bins && along[e + 2].size() >= 2)))
      e += along[e + 1].size() >= 2 ? 1 : 2;
    const double r0 = lo + double(b) * bin, r1 = lo + double(e + 1) * bin;
    std::vector<double> t;
    for (std::size_t k = b; k <= e; ++k)
      t.insert(t.end(), along[k].begin(), along[k].end());
    b = e + 1;
    if (r1 - r0 > options.max_section || t.size() < options.min_points) continue;
    const double t0 = Quantile(t, 0.005), t1 = Quantile(t, 0.995);
    if (t1 - t0 < std::max(options.min_length, 3 * (r1 - r0))) continue;
    strips.push_back({n, axis, m, offset, r0, r1, t0, t1, primitive, t.size()});
  }
}

// Step 2': the strips of a piece spanning two ways (an X of diagonal braces: detection finds their
// broad faces as one plane, not the narrow ones across, so no pair of planes gives their
// direction): the directions in the plane, in 1° steps then 0.1°, along which the points
// projected across pile into the densest 0.1 m (the bars' width and a margin); a direction that
// piles more than its neighbours is a bar's, whose strip is the bins about the peak holding a
// quarter of the peak's count or more (the other diagonal crosses every bin thinly).
void DiagonalStrips(const std::vector<V>& on_plane, const V& n, double offset,
                    std::size_t primitive, const SteelSearchOptions& options,
                    std::vector<Strip>& strips) {
  const V u = n.unitOrthogonal(), w = n.cross(u);
  const double bin = options.cell;
  const int window = std::max(1, static_cast<int>(std::lround(0.1 / bin)));
  // The densest window across direction θ: its count and the bins' histogram.
  auto pile = [&](double theta, std::vector<int>* histogram, double* lo_out) {
    const V axis = std::cos(theta) * u + std::sin(theta) * w, m = axis.cross(n);
    double lo = 1e300, hi = -1e300;
    for (const V& p : on_plane) {
      lo = std::min(lo, p.dot(m));
      hi = std::max(hi, p.dot(m));
    }
    std::vector<int> h(static_cast<std::size_t>((hi - lo) / bin) + 2, 0);
    for (const V& p : on_plane)
      ++h[static_cast<std::size_t>((p.dot(m) - lo) / bin)];
    int best = 0, sum = 0;
    for (std::size_t k = 0; k < h.size(); ++k) {
      sum += h[k] - (k >= std::size_t(window) ? h[k - window] : 0);
      best = std::max(best, sum);
    }
    if (histogram) *histogram = std::move(h);
    if (lo_out) *lo_out = lo;
    return best;
  };
  std::vector<int> score(180);
  for (int k = 0; k < 180; ++k)
    score[k] = pile(k * kDegree, nullptr, nullptr);
  for (int k = 0; k < 180; ++k) {
    const int before = score[(k + 179) % 180], after = score[(k + 1) % 180];
    if (score[k] < int(options.min_points) || score[k] < before || score[k] <= after) continue;
    double theta = k * kDegree;
    int best = score[k];
    for (int f = -10; f <= 10; ++f) {
      const int sc = pile((k + 0.1 * f) * kDegree, nullptr, nullptr);
      if (sc > best) {
        best = sc;
        theta = (k + 0.1 * f) * kDegree;
      }
    }
    // The bins about the peak at θ; then θ from the principal direction of their points (the
    // window is wider than a bar, so neighbouring tenths of a degree pile alike, and 0.1° over a
    // 6.6 m brace spreads its face by 12 mm).
    double lo = 0, r0 = 0, r1 = 0;
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<int> h;
      pile(theta, &h, &lo);
      const std::size_t peak = std::max_element(h.begin(), h.end()) - h.begin();
      const int floor = std::max(2, h[peak] / 4);
      std::size_t b = peak, e = peak;
      while (b > 0 && h[b - 1] >= floor)
        --b;
      while (e + 1 < h.size() && h[e + 1] >= floor)
        ++e;
      r0 = lo + double(b) * bin;
      r1 = lo + double(e + 1) * bin;
      if (pass == 1) break;
      const V m = (std::cos(theta) * u + std::sin(theta) * w).cross(n);
      Eigen::Matrix2d moments = Eigen::Matrix2d::Zero();
      Eigen::Vector2d mean = Eigen::Vector2d::Zero();
      double count = 0;
      for (const V& p : on_plane)
        if (p.dot(m) >= r0 && p.dot(m) < r1) {
          mean += Eigen::Vector2d(p.dot(u), p.dot(w));
          ++count;
        }
      if (count < 3) break;
      mean /= count;
      for (const V& p : on_plane)
        if (p.dot(m) >= r0 && p.dot(m) < r1) {
          const Eigen::Vector2d q = Eigen::Vector2d(p.dot(u), p.dot(w)) - mean;
          moments += q * q.transpose();
        }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> solver(moments);
      const Eigen::Vector2d principal = solver.eigenvectors().col(1);
      theta = std::atan2(principal.y(), principal.x());
    }
    const V axis = std::cos(theta) * u + std::sin(theta) * w, m = axis.cross(n);
    std::vector<double> t;
    for (const V& p : on_plane)
      if (p.dot(m) >= r0 && p.dot(m) < r1) t.push_back(p.dot(axis));
    if (r1 - r0 > options.max_section || t.size() < options.min_points) continue;
    const double t0 = Quantile(t, 0.005), t1 = Quantile(t, 0.995);
    if (t1 - t0 < std::max(options.min_length, 3 * (r1 - r0))) continue;
    strips.push_back({n, axis, m.normalized(), offset, r0, r1, t0, t1, primitive, t.size()});
  }
}

// A member made from a strip: the feature, and its weight among the strips of one member (the
// points on its outline).
struct Member {
  Feature feature;
  SectionFit fit;
  std::vector<SectionFit> ranked;  // every section tried, best first (fit is the front)
  double weight = 0;
  // Its frame: the strip's (n, m across the axis), the section's centre line through `centre`,
  // its extent [from, to] along the axis; the outline placed in (s, r).
  V n, m, axis, centre;
  double offset = 0, from = 0, to = 0;
  std::vector<Point2> outline;
  Strip strip;                  // what it was made from: remade with another section (BreakNearTie)
  std::vector<Point2> profile;  // the fit's (moved onto a row: SnapToRows)
  bool weak = false;            // explains under min_sized_explained: cuts others, is not modelled
};

// A point around a strip in the strip's frame: s off its plane (along n), r across (along m),
// t along the axis.
struct Local {
  double s, r, t;
};

std::vector<Local> PointsAround(const Strip& strip, double reach, const SteelSearchOptions& options,
                                const PointsInBox& points) {
  const double w = options.max_section;
  const V o = -strip.offset * strip.n;
  V lo = V::Constant(1e300), hi = V::Constant(-1e300);
  for (int corner = 0; corner < 8; ++corner) {
    const V c = o + (corner & 1 ? w : -w) * strip.n +
                (corner & 2 ? strip.r1 + w : strip.r0 - w) * strip.m +
                (corner & 4 ? strip.t1 + reach : strip.t0 - reach) * strip.axis;
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  }
  std::vector<Local> out;
  for (const Vec3& q : points(A(lo), A(hi))) {
    const V p = E(q);
    const Local l{strip.n.dot(p) + strip.offset, strip.m.dot(p), strip.axis.dot(p)};
    if (std::abs(l.s) <= w && l.r >= strip.r0 - w && l.r <= strip.r1 + w &&
        l.t >= strip.t0 - reach && l.t <= strip.t1 + reach)
      out.push_back(l);
  }
  return out;
}

// Step 3: the member's own profile about a strip (the header's persistence and connection).
std::vector<Point2> Profile(const Strip& strip, const std::vector<Local>& around,
                            const SteelSearchOptions& options) {
  const double w = options.max_section, cell = options.cell;
  const int ns = static_cast<int>(2 * w / cell) + 1;
  const int nr = static_cast<int>((strip.r1 - strip.r0 + 2 * w) / cell) + 1;
  const int bins = std::max(1, static_cast<int>((strip.t1 - strip.t0) / options.axial_bin) + 1);
  const int words = (bins + 63) / 64;
  std::vector<std::uint64_t> seen(std::size_t(ns) * nr * words, 0);
  auto cell_of = [&](const Local& l) {
    const int i = std::clamp(static_cast<int>((l.s + w) / cell), 0, ns - 1);
    const int k = std::clamp(static_cast<int>((l.r - strip.r0 + w) / cell), 0, nr - 1);
    return std::pair{i, k};
  };
  for (const Local& l : around) {
    if (l.t < strip.t0 || l.t > strip.t1) continue;
    const auto [i, k] = cell_of(l);
    const int b = std::min(bins - 1, static_cast<int>((l.t - strip.t0) / options.axial_bin));
    seen[(std::size_t(i) * nr + k) * words + b / 64] |= std::uint64_t{1} << (b % 64);
  }
  std::vector<char> persistent(std::size_t(ns) * nr, 0);
  for (std::size_t c = 0; c < persistent.size(); ++c) {
    int count = 0;
    for (int k = 0; k < words; ++k)
      count += std::popcount(seen[c * words + k]);
    persistent[c] = count >= options.persistence * bins;
  }
  // Connected to the strip's own cells, on its plane, across gaps up to `bridge` (a station
  // below a beam sees its bottom flange and its top flange's underside, the web between hidden):
  // on a grid of coarse cells, each holding a persistent cell or not.
  const int ratio = std::max(1, static_cast<int>(options.bridge / 4 / cell));
  const int cs = ns / ratio + 1, cr = nr / ratio + 1;
  std::vector<char> coarse(std::size_t(cs) * cr, 0), member(coarse.size(), 0);
  for (int i = 0; i < ns; ++i)
    for (int k = 0; k < nr; ++k)
      if (persistent[std::size_t(i) * nr + k]) coarse[std::size_t(i / ratio) * cr + k / ratio] = 1;
  std::deque<std::pair<int, int>> queue;
  const int i0 = static_cast<int>(w / cell), margin = static_cast<int>(w / cell);
  for (int k = margin; k < nr - margin; ++k)
    if (persistent[std::size_t(i0) * nr + k]) {
      const std::size_t c = std::size_t(i0 / ratio) * cr + k / ratio;
      if (!member[c]) queue.emplace_back(i0 / ratio, k / ratio);
      member[c] = 1;
    }
  while (!queue.empty()) {
    const auto [i, k] = queue.front();
    queue.pop_front();
    for (int di = -4; di <= 4; ++di)
      for (int dk = -4; dk <= 4; ++dk) {
        const int a = i + di, b = k + dk;
        if (a < 0 || a >= cs || b < 0 || b >= cr) continue;
        const std::size_t c = std::size_t(a) * cr + b;
        if (!coarse[c] || member[c]) continue;
        member[c] = 1;
        queue.emplace_back(a, b);
      }
  }
  // A few points a cell: a face seen square on from near holds thousands a cell, a side seen from
  // afar a few, and both bound the section.
  std::vector<Point2> profile;
  std::vector<std::uint8_t> taken(persistent.size(), 0);
  for (const Local& l : around) {
    if (l.t < strip.t0 || l.t > strip.t1) continue;
    const auto [i, k] = cell_of(l);
    const std::size_t c = std::size_t(i) * nr + k;
    if (persistent[c] && member[std::size_t(i / ratio) * cr + k / ratio] &&
        taken[c] < options.points_per_cell) {
      ++taken[c];
      profile.push_back({l.s, l.r});
    }
  }
  if (profile.size() > options.max_profile_points) {  // evenly thinned
    std::vector<Point2> thinned;
    const double step = double(profile.size()) / double(options.max_profile_points);
    for (double x = 0; x < double(profile.size()); x += step)
      thinned.push_back(profile[static_cast<std::size_t>(x)]);
    profile = std::move(thinned);
  }
  return profile;
}

// Step 4: the member's extent along the axis from the strip's, [from, to] in t.
struct Extent {
  double from = 0, to = 0;
  std::uint64_t on = 0;  // points on the outline within it
};

// The median of the last few member bins' counts (points thin out with range).
double RecentMedian(const std::deque<double>& recent) {
  std::vector<double> v(recent.begin(), recent.end());
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

Extent MemberExtent(const Strip& strip, const std::vector<Local>& around, const SectionFit& fit,
                    double reach, const SteelSearchOptions& options) {
  const std::vector<Point2> outline = PlacedOutline(fit);
  double lo_s = 1e300, hi_s = -1e300, lo_r = 1e300, hi_r = -1e300;
  for (const Point2& p : outline) {
    lo_s = std::min(lo_s, p[0]);
    hi_s = std::max(hi_s, p[0]);
    lo_r = std::min(lo_r, p[1]);
    hi_r = std::max(hi_r, p[1]);
  }
  // Bins holding a few of the strip's face points each, however far the station.
  const double density = double(strip.points) / std::max(strip.t1 - strip.t0, 1e-3);
  const double step =
      std::clamp(options.extent_points / density, options.extent_bin, 6 * options.extent_bin);
  const double band = 2 * options.fit.tolerance, start = strip.t0 - reach;
  const int bins = static_cast<int>((strip.t1 - strip.t0 + 2 * reach) / step) + 1;
  std::vector<double> on(bins, 0), off(bins, 0);
  std::vector<double> first(bins, 1e300), last(bins, -1e300);
  for (const Local& l : around) {
    if (l.s < lo_s - band || l.s > hi_s + band || l.r < lo_r - band || l.r > hi_r + band) continue;
    const int b = std::clamp(static_cast<int>((l.t - start) / step), 0, bins - 1);
    if (std::abs(SignedOutlineDistance(outline, {l.s, l.r})) > band) {
      ++off[b];
      continue;
    }
    ++on[b];
    first[b] = std::min(first[b], l.t);
    last[b] = std::max(last[b], l.t);
  }
  const int b0 = std::clamp(static_cast<int>((strip.t0 - start) / step), 0, bins - 1);
  const int b1 = std::clamp(static_cast<int>((strip.t1 - start) / step), 0, bins - 1);
  // A bin continues the member when it holds points on the outline (a share of those of the
  // member bins just passed), more than off it; bins between are crossed up to max_gap
  // (occlusion) unless a face across the member fills the bounding rectangle off the outline.
  // A column the member frames into may still be crossed (its web lies on a beam's outline):
  // CutAtMembers cuts it there.
  // A run of `continuity` metres of bins each holding a few points on the outline and fewer off
  // it continues the member too, however few beside the reference: where the station that saw
  // the strip is hidden (a column's web behind the pipes on the beam in front of it), another
  // still sees a face of it from afar, a tenth as dense.
  const int run_bins = std::max(1, static_cast<int>(std::ceil(options.continuity / step)));
  auto walk = [&](int end, int direction) {
    std::deque<double> recent;
    for (int k = 0; k < 6; ++k) {
      const int b = end - k * direction;
      if (b < b0 || b > b1) break;
      recent.push_back(on[b]);
    }
    int run = 0;  // consecutive sparse bins on the outline just passed
    // Bins since the first of the latest bins that continue the member (0: none), one weak bin
    // among them forgiven (a far station's few points a bin).
    int streak = 0, misses = 0;
    for (int b = end + direction; b >= 0 && b < bins; b += direction) {
      // A gap up to max_gap; a streak begun within it goes on (it may yet resume the member).
      if (streak == 0 && double(std::abs(b - end)) * step > options.max_gap + step) break;
      const double reference = RecentMedian(recent);
      if (off[b] > on[b] && off[b] >= std::max(3.0, 0.5 * reference)) break;
      const bool sparse = on[b] >= 3 && on[b] >= 2 * off[b];
      run = sparse ? run + 1 : 0;
      if ((on[b] < std::max(3.0, 0.15 * reference) || on[b] < off[b]) && run < run_bins) {
        if (streak > 0 && ++misses < 2)
          ++streak;
        else
          streak = misses = 0;
        continue;
      }
      misses = 0;
      // The sparse bins of a run are on the outline too: the run is all of the streak.
      streak = std::max(streak + 1, run);
      // Past a gap the member resumes with a bin half as full as those before it (a face seen again
      // past what hid it) or over `resume` metres of bins: a surface crossing the member obliquely
      // past its end (the floor 0.35 m past a brace's foot: 9 points in a bin against the bar's
      // 55) lies on the outline over a few centimetres only.
      const bool full = on[b] >= 0.5 * reference;
      if (std::abs(b - end) > streak && !full &&
          (streak < 2 || double(streak) * step < options.resume))
        continue;
      end = b;
      recent.push_back(on[b]);
      if (recent.size() > 6) recent.pop_front();
    }
    return end;
  };
  const int from = walk(b0, -1), to = walk(b1, +1);
  Extent extent{1e300, -1e300, 0};
  // The ends: the outermost point on the outline in the end bins or the bins just past them
  // (where the member meets a face across it, whose points swamp the bin).
  for (int b = std::max(0, from - 1); b <= std::min(bins - 1, to + 1); ++b) {
    extent.from = std::min(extent.from, first[b]);
    extent.to = std::max(extent.to, last[b]);
    if (b >= from && b <= to) extent.on += static_cast<std::uint64_t>(on[b]);
  }
  return extent;
}

// `section`: the ranked section of this designation is taken rather than the best.
std::optional<Member> MemberOfStrip(const Strip& strip, const ModelInputPrimitive& plane,
                                    const StandardsCatalogue& catalogue,
                                    const SteelSearchOptions& options, const PointsInBox& points,
                                    const std::string* section = nullptr) {
  // Metres past the strip that other faces may carry the member: a column's web seen from a
  // station beside it is hidden from the beam in front up past the pipes on it (3.8–5.4 m on the
  // rack), and its plane piece ends there.
  const double reach = 4.0;
  const std::vector<Local> around = PointsAround(strip, reach, options, points);
  const std::vector<Point2> profile = Profile(strip, around, options);
  const std::vector<SectionFit> ranked = RankSections(profile, catalogue, options.fit);
  std::optional<SectionFit> fit;
  for (const SectionFit& f : ranked)
    if (!section || f.section.designation == *section) {
      fit = f;
      break;
    }
  if (!fit || fit->explained < options.min_explained || fit->inside > options.max_inside)
    return std::nullopt;
  const Extent extent = MemberExtent(strip, around, *fit, reach, options);
  if (extent.to - extent.from < options.min_length) return std::nullopt;
  const V o = -strip.offset * strip.n;
  const V centre = o + fit->centre[0] * strip.n + fit->centre[1] * strip.m;
  SteelFeature steel;
  steel.start = A(centre + extent.from * strip.axis);
  steel.end = A(centre + extent.to * strip.axis);
  steel.up = A((fit->up[0] * strip.n + fit->up[1] * strip.m).normalized());
  steel.kind = KindOf(fit->section.shape);
  steel.depth = fit->section.depth;
  steel.width = fit->section.width;
  steel.web_thickness = fit->section.web_thickness;
  steel.flange_thickness = fit->section.flange_thickness;
  Member member;
  member.feature.geometry = steel;
  member.feature.standard = {fit->section.standard, fit->section.designation, ""};
  member.feature.sources = {{plane.scan_id, plane.label, plane.points}};
  member.fit = *fit;
  member.ranked = ranked;
  member.weight = double(extent.on) * fit->score;
  member.n = strip.n;
  member.m = strip.m;
  member.axis = strip.axis;
  member.centre = centre;
  member.offset = strip.offset;
  member.from = extent.from;
  member.to = extent.to;
  member.outline = PlacedOutline(*fit);
  member.strip = strip;
  member.profile = profile;
  member.weak = fit->explained < options.min_sized_explained;

  return member;
}

double LineDistance(const V& p, const V& a, const V& d) {
  const V w = p - a;
  return (w - d * d.dot(w)).norm();
}

// Step 5: whether `m` is (a view of) the accepted member `a`; widens `a` when it is the same
// section on the same line.
bool SameMember(Member& a, const Member& m) {
  auto& sa = std::get<SteelFeature>(a.feature.geometry);
  const auto& sm = std::get<SteelFeature>(m.feature.geometry);
  const V a0 = E(sa.start), a1 = E(sa.end), d = (a1 - a0).normalized();
  const V m0 = E(sm.start), m1 = E(sm.end);
  if (std::abs(d.dot((m1 - m0).normalized())) < std::cos(kDegree)) return false;
  const double half = 0.5 * std::max(sa.depth, sa.width);
  const double off = LineDistance(0.5 * (m0 + m1), a0, d);
  if (off > half) return false;
  double f0 = (m0 - a0).dot(d), f1 = (m1 - a0).dot(d);
  if (f0 > f1) std::swap(f0, f1);
  const double length = (a1 - a0).norm();
  // Apart along the line: members in line (beams either side of a column) are two.
  if (std::min(f1, length) - std::max(f0, 0.0) < 0) return false;
  const bool same = a.feature.standard.size == m.feature.standard.size && off < 0.02 &&
                    std::abs(E(sa.up).dot(E(sm.up))) > std::cos(5 * kDegree);
  if (same) {
    const V start = a0 + std::min(0.0, f0) * d, end = a0 + std::max(length, f1) * d;
    sa.start = A(start);
    sa.end = A(end);
    a.from = (start - a.centre).dot(a.axis);
    a.to = (end - a.centre).dot(a.axis);
    for (const FeatureSource& source : m.feature.sources)
      if (std::find(a.feature.sources.begin(), a.feature.sources.end(), source) ==
          a.feature.sources.end())
        a.feature.sources.push_back(source);
  }
  return true;
}

// The interval of t in [from, to] where a's centre line c + t·d runs inside b's solid's box
// (shrunk by `inset`), or an empty one (lo > hi).
std::pair<double, double> InsideBox(const Member& a, const Member& b, double inset) {
  const auto& sb = std::get<SteelFeature>(b.feature.geometry);
  const V b0 = E(sb.start), db = (E(sb.end) - b0).normalized(), up = E(sb.up);
  const V side = db.cross(up);
  double lo = a.from, hi = a.to;
  const std::pair<V, double> slabs[3] = {
      {db, 0.5 * (E(sb.end) - b0).norm()}, {up, 0.5 * sb.depth}, {side, 0.5 * sb.width}};
  const V mid = 0.5 * (b0 + E(sb.end));
  for (const auto& [dir, half] : slabs) {
    const double p = (a.centre - mid).dot(dir), q = a.axis.dot(dir), h = half - inset;
    if (std::abs(q) < 1e-12) {
      if (std::abs(p) > h) return {1, 0};
      continue;
    }
    double t0 = (-h - p) / q, t1 = (h - p) / q;
    if (t0 > t1) std::swap(t0, t1);
    lo = std::max(lo, t0);
    hi = std::min(hi, t1);
  }
  return {lo, hi};
}

// Members do not pass through one another: where a member's centre line runs inside another's
// box, the points in the space both claim are given to the outline each lies nearer; the member
// that explains fewer of them is cut there (a beam's extent carried across the column it frames
// into by the column's coplanar web: the column's flanges claim the rest). A member's end inside
// another's box is trimmed to it.
std::vector<Member> CutAtMembers(std::vector<Member> members, const SteelSearchOptions& options,
                                 const PointsInBox& points) {
  const double band = 2 * options.fit.tolerance;
  struct Crossing {
    std::size_t member, other;
    double lo, hi, other_at, margin;
  };
  auto local = [](const Member& m, const V& p) {
    return Local{m.n.dot(p) + m.offset, m.m.dot(p), m.axis.dot(p)};
  };
  std::vector<Crossing> crossings;
  for (std::size_t i = 0; i < members.size(); ++i)
    for (std::size_t k = 0; k < members.size(); ++k) {
      const Member& a = members[i];
      const Member& b = members[k];
      if (i == k || std::abs(a.axis.dot(b.axis)) > std::cos(10 * kDegree)) continue;
      // Bars of an X-brace cross each other (bolted where they meet), framing into neither.
      if (std::get<SteelFeature>(a.feature.geometry).kind == SectionKind::kBar &&
          std::get<SteelFeature>(b.feature.geometry).kind == SectionKind::kBar)
        continue;
      const auto [lo, hi] = InsideBox(a, b, 0.002);
      if (hi - lo < 0.01) continue;
      V box_lo = V::Constant(1e300), box_hi = V::Constant(-1e300);
      for (const Point2& p : a.outline)
        for (const double t : {lo, hi}) {
          const V c = -a.offset * a.n + p[0] * a.n + p[1] * a.m + t * a.axis;
          box_lo = box_lo.cwiseMin(c - V::Constant(band));
          box_hi = box_hi.cwiseMax(c + V::Constant(band));
        }
      double on_a = 0, on_b = 0;
      for (const Vec3& q : points(A(box_lo), A(box_hi))) {
        const Local la = local(a, E(q)), lb = local(b, E(q));
        if (la.t < lo || la.t > hi || lb.t < b.from || lb.t > b.to) continue;
        const double da = std::abs(SignedOutlineDistance(a.outline, {la.s, la.r}));
        const double db = std::abs(SignedOutlineDistance(b.outline, {lb.s, lb.r}));
        // Far from both, or as near either (a column's web coplanar with a beam's): no say.
        if (std::min(da, db) > band || std::abs(da - db) < options.fit.tolerance) continue;
        (da < db ? on_a : on_b) += 1;
      }
      // An end inside the other's box is carried past where the member ends (into the column it
      // frames into): trimmed at the box's face whatever the points say.
      const bool end_inside = lo <= a.from + 1e-9 || hi >= a.to - 1e-9;
      if (on_b <= on_a && !end_inside) continue;
      const V w = a.centre + 0.5 * (lo + hi) * a.axis - b.centre;
      // By the points first; ends the points leave undecided after them.
      const double margin = on_b > on_a ? (on_b - on_a) / (on_a + on_b) : 0;
      crossings.push_back({i, k, lo, hi, w.dot(b.axis), margin});
    }
  // The clearest first: once a beam is cut at a column, the column is no longer crossed there.
  std::sort(crossings.begin(), crossings.end(),
            [](const Crossing& x, const Crossing& y) { return x.margin > y.margin; });
  std::vector<std::vector<std::pair<double, double>>> cuts(members.size());
  for (const Crossing& c : crossings) {
    const bool other_cut = std::any_of(
        cuts[c.other].begin(), cuts[c.other].end(), [&](const std::pair<double, double>& cut) {
          return c.other_at >= cut.first - 0.01 && c.other_at <= cut.second + 0.01;
        });
    if (!other_cut) cuts[c.member].emplace_back(c.lo, c.hi);
  }
  std::vector<Member> out;
  for (std::size_t i = 0; i < members.size(); ++i) {
    std::sort(cuts[i].begin(), cuts[i].end());
    double from = members[i].from;
    cuts[i].emplace_back(members[i].to, members[i].to);
    for (const auto& [lo, hi] : cuts[i]) {
      if (lo - from >= options.min_length) {
        Member piece = members[i];
        piece.from = from;
        piece.to = lo;
        auto& steel = std::get<SteelFeature>(piece.feature.geometry);
        steel.start = A(piece.centre + from * piece.axis);
        steel.end = A(piece.centre + lo * piece.axis);
        out.push_back(std::move(piece));
      }
      from = std::max(from, hi);
    }
  }
  return out;
}

std::vector<FrameMember> Frame(const std::vector<Member>& members) {
  std::vector<FrameMember> frame;
  for (const Member& m : members)
    frame.push_back({&m.feature, m.weight, m.weak});
  return frame;
}

// Near ties broken by the frame's mates (steel_frame.hpp, section_fit.hpp's BreakNearTie): a member
// taking another section is made again from its strip with it, kept as it was where that fails.
void BreakNearTies(std::vector<Member>& members, std::span<const ModelInputPrimitive> planes,
                   const StandardsCatalogue& catalogue, const SteelSearchOptions& options,
                   const PointsInBox& points) {
  const std::vector<FrameMember> frame = Frame(members);
  std::vector<std::pair<std::size_t, std::string>> remade;
  for (std::size_t i = 0; i < members.size(); ++i) {
    const Member& a = members[i];
    if (a.ranked.size() < 2 || a.ranked[0].score - a.ranked[1].score > options.fit.tie_margin)
      continue;
    const std::vector<SectionVote> votes = FrameVotes(frame, i);
    const std::size_t k = BreakNearTie(a.ranked, votes, options.fit.tie_margin);
    if (k != 0) remade.emplace_back(i, a.ranked[k].section.designation);
  }
  for (const auto& [i, section] : remade) {
    const Member& a = members[i];
    auto member =
        MemberOfStrip(a.strip, planes[a.strip.primitive], catalogue, options, points, &section);
    if (member) members[i] = std::move(*member);
  }
}

// Members moved onto their row's line (steel_frame.hpp's RowShift) where their fit there scores
// within `fit.tie_margin` of where they were (the rack's bent 2 y− column, 11 mm off: 0.735 →
// 0.786).
void SnapToRows(std::vector<Member>& members, const SteelSearchOptions& options) {
  const std::vector<FrameMember> frame = Frame(members);
  std::vector<V> shifts(members.size(), V::Zero());
  for (std::size_t i = 0; i < members.size(); ++i) {
    const V delta = E(RowShift(frame, i, options.row_reach));
    if (delta.squaredNorm() == 0) continue;
    const Member& a = members[i];
    SectionFit moved = a.fit;
    moved.centre = {a.fit.centre[0] + delta.dot(a.n), a.fit.centre[1] + delta.dot(a.m)};
    moved = ScorePlacement(a.profile, moved, options.fit);
    if (moved.score >= a.fit.score - options.fit.tie_margin) shifts[i] = delta;
  }
  for (std::size_t i = 0; i < members.size(); ++i) {
    if (shifts[i].squaredNorm() == 0) continue;
    Member& a = members[i];
    auto& steel = std::get<SteelFeature>(a.feature.geometry);
    a.centre += shifts[i];
    a.fit.centre = {a.fit.centre[0] + shifts[i].dot(a.n), a.fit.centre[1] + shifts[i].dot(a.m)};
    a.outline = PlacedOutline(a.fit);
    steel.start = A(E(steel.start) + shifts[i]);
    steel.end = A(E(steel.end) + shifts[i]);
  }
}

// The search on `points` (flagged ones left out by the caller); the copies' test on `flagged`
// (the same points with their flags and scans: it names their sources).
SteelSearchResult Search(std::span<const ModelInputPrimitive> primitives,
                         const StandardsCatalogue& catalogue, const SteelSearchOptions& options,
                         const PointsInBox& points, const FlaggedPointsInBox& flagged) {
  SteelSearchResult result;
  std::vector<ModelInputPrimitive> planes;
  for (const ModelInputPrimitive& p : primitives)
    if (p.surface.type == PrimitiveType::kPlane) planes.push_back(p);
  const std::vector<Direction> directions = MemberDirections(planes, options);
  result.directions = directions.size();
  std::vector<Member> members;
  for (std::size_t i = 0; i < planes.size(); ++i) {
    const V n = E(planes[i].surface.normal).normalized();
    const double offset = planes[i].surface.offset;
    for (const ModelInputPiece& piece : planes[i].pieces) {
      if (piece.points < options.min_points) continue;
      V span = E(piece.box_max) - E(piece.box_min);
      std::sort(span.data(), span.data() + 3);
      const bool two_ways = span[1] > options.max_piece_span;
      if (two_ways && piece.points > options.max_diagonal_piece_points) continue;
      const V margin = V::Constant(options.plane_tolerance + 0.01);
      std::vector<V> on_plane;
      for (const Vec3& q : points(A(E(piece.box_min) - margin), A(E(piece.box_max) + margin)))
        if (std::abs(n.dot(E(q)) + offset) <= options.plane_tolerance) on_plane.push_back(E(q));
      if (on_plane.size() < options.min_points) continue;
      std::vector<Strip> strips;
      if (two_ways) DiagonalStrips(on_plane, n, offset, i, options, strips);
      for (const Direction& d : directions)
        if (!two_ways && std::abs(d.d.dot(n)) < std::sin(2 * kDegree))
          StripsAlong(on_plane, n, offset, (d.d - d.d.dot(n) * n).normalized(), i, options, strips);
      result.strips += strips.size();
      for (const Strip& strip : strips)
        if (auto member = MemberOfStrip(strip, planes[i], catalogue, options, points)) {
          ++result.fitted;
          members.push_back(std::move(*member));
        }
    }
  }
  BreakNearTies(members, planes, catalogue, options, points);
  // Weak members last: a line's sized views are accepted before them.
  std::sort(members.begin(), members.end(), [](const Member& a, const Member& b) {
    return a.weak != b.weak ? b.weak : a.weight > b.weight;
  });
  std::vector<Member> accepted;
  for (const Member& m : members) {
    bool known = false;
    for (Member& a : accepted)
      if (SameMember(a, m)) {
        known = true;
        break;
      }
    if (!known) accepted.push_back(m);
  }
  std::vector<Member> cut = CutAtMembers(std::move(accepted), options, points);
  SnapToRows(cut, options);
  for (Member& m : cut)
    if (!m.weak) result.members.push_back(std::move(m.feature));
  SteelRepeatResult copies = FindRepeatedBars(result.members, options.repeat, flagged);
  result.repeated = copies.members.size();
  result.flagged_left_out += copies.flagged_left_out;
  for (Feature& f : copies.members)
    result.members.push_back(std::move(f));
  return result;
}

}  // namespace

SteelSearchResult FindSteelMembers(std::span<const ModelInputPrimitive> primitives,
                                   const StandardsCatalogue& catalogue,
                                   const SteelSearchOptions& options, const PointsInBox& points) {
  if (!points) return {};
  return Search(primitives, catalogue, options, points,
                [&points](const Vec3& min, const Vec3& max) {
                  return FlaggedPoints{points(min, max), {}, {}};
                });
}

SteelSearchResult FindSteelMembers(std::span<const ModelInputPrimitive> primitives,
                                   const StandardsCatalogue& catalogue,
                                   const SteelSearchOptions& options,
                                   const FlaggedPointsInBox& points) {
  if (!points) return {};
  std::uint64_t left_out = 0;
  const PointsInBox kept = [&points, &left_out](const Vec3& min, const Vec3& max) {
    FlaggedPoints found = points(min, max);
    if (found.flags.empty()) return std::move(found.points);
    std::vector<Vec3> out;
    out.reserve(found.points.size());
    for (std::size_t i = 0; i < found.points.size(); ++i) {
      if (found.flags[i] != 0) {
        ++left_out;
        continue;
      }
      out.push_back(found.points[i]);
    }
    return out;
  };
  SteelSearchResult result = Search(primitives, catalogue, options, kept, points);
  result.flagged_left_out += left_out;
  return result;
}

}  // namespace asbuilt
