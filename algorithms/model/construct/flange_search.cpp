#include "algorithms/model/construct/flange_search.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>

#include "algorithms/vec3_eigen.hpp"

namespace asbuilt {
namespace {

using model_geometry::E;
using model_geometry::V;

}  // namespace

double AngularCoverage(std::vector<double>& angles) {
  if (angles.size() < 2) return 0;
  std::sort(angles.begin(), angles.end());
  double gap = angles.front() + 2 * std::numbers::pi - angles.back();
  for (std::size_t i = 1; i < angles.size(); ++i)
    gap = std::max(gap, angles[i] - angles[i - 1]);
  return 2 * std::numbers::pi - gap;
}

double CoverageLeavingOneOut(std::vector<double>& angles) {
  if (angles.size() < 3) return 0;
  std::sort(angles.begin(), angles.end());
  const std::size_t n = angles.size();
  // gap[i]: from angles[i] on to the next, round the circle.
  auto gap = [&](std::size_t i) {
    return i + 1 < n ? angles[i + 1] - angles[i] : angles[0] + 2 * std::numbers::pi - angles[i];
  };
  double widest = 0;
  for (std::size_t i = 0; i < n; ++i)  // leaving out angles[i] joins the gaps either side of it
    widest = std::max(widest, gap((i + n - 1) % n) + gap(i));
  return 2 * std::numbers::pi - widest;
}

std::vector<Rim> FindRims(const RimSearch& search, std::span<const Vec3> points) {
  const V o = E(search.origin), d = E(search.axis).normalized();
  const V u = d.unitOrthogonal(), w = d.cross(u);
  const double bin = std::max(0.005, search.thickness / 3);
  const double lo = -search.reach, hi = search.length + search.reach;
  const std::size_t bins = static_cast<std::size_t>(std::ceil((hi - lo) / bin)) + 1;
  std::vector<std::vector<double>> angles(bins), radii(bins);
  for (const Vec3& p : points) {
    const V r = E(p) - o;
    const double t = r.dot(d);
    if (t < lo || t > hi) continue;
    const V radial = r - t * d;
    if (std::abs(radial.norm() - search.rim_radius) > search.tolerance) continue;
    const auto b = static_cast<std::size_t>((t - lo) / bin);
    angles[b].push_back(std::atan2(radial.dot(w), radial.dot(u)));
    radii[b].push_back(radial.norm());
  }
  // Runs of occupied bins; a rim is one no longer than a pair of flanges back to back.
  std::vector<Rim> rims;
  const double longest =
      2 * search.thickness + search.tolerance + 2 * bin + search.silhouette_spread;
  for (std::size_t b = 0; b < bins;) {
    if (angles[b].empty()) {
      ++b;
      continue;
    }
    // A run goes on over one empty bin (a sparse rim at range) but not two.
    std::size_t e = b;
    std::vector<double> run, run_radii;
    while (e < bins && (!angles[e].empty() || (e + 1 < bins && !angles[e + 1].empty()))) {
      run.insert(run.end(), angles[e].begin(), angles[e].end());
      run_radii.insert(run_radii.end(), radii[e].begin(), radii[e].end());
      ++e;
    }
    const double from = lo + b * bin, to = lo + e * bin;
    Rim rim{from, to, run.size(), 0};
    rim.coverage = AngularCoverage(run);
    std::nth_element(run_radii.begin(), run_radii.begin() + run_radii.size() / 2, run_radii.end());
    rim.radius = run_radii[run_radii.size() / 2];
    if (to - from <= longest && rim.points >= search.min_points &&
        rim.coverage >= search.min_coverage)
      rims.push_back(rim);
    b = e;
  }
  return rims;
}

namespace {

struct FaceBin {
  std::vector<double> angles;  // of the annulus points
  std::vector<double> radii;   // theirs, from the axis
  double along = 0;            // sum of their positions along the axis
  std::size_t inside = 0;      // points well inside the pipe's radius
};

// The outside radius the points of a face show: the mean of its three farthest from the axis
// (the largest alone is a mixed pixel's or the noise's as often as the edge's), 0 when under
// `min_points` show the face.
double OutsideRadius(std::vector<double> radii, std::size_t min_points) {
  if (radii.size() < std::max<std::size_t>(min_points, 3)) return 0;
  std::sort(radii.begin(), radii.end(), std::greater<>());
  return (radii[0] + radii[1] + radii[2]) / 3;
}

// Points on the pipe's own surface along the axis in (from, to).
std::size_t SurfacePoints(const std::vector<double>& surface, double from, double to) {
  return static_cast<std::size_t>(
      std::count_if(surface.begin(), surface.end(), [&](double t) { return t > from && t < to; }));
}

}  // namespace

namespace {

struct Face {
  double at;
  std::size_t points;
  double coverage;
  std::vector<double> radii;  // of its points from the axis
};

// The pair a face alone (at f.at) is one side of: the side where the pipe's surface is hidden
// (the flanges cover it for a pair's width), else where a few points show the other face, else
// the caller's side.
Rim PairOfFace(const Face& f, const FaceSearch& search, const std::vector<double>& surface,
               const std::vector<double>& annulus) {
  const double width = 2 * search.thickness, margin = 0.5 * search.bin;
  std::size_t past = SurfacePoints(surface, f.at + margin, f.at + width),
              before = SurfacePoints(surface, f.at - width, f.at - margin);
  bool after = past < before;
  if (past == before) {
    past = SurfacePoints(annulus, f.at + width - search.bin, f.at + width + search.bin);
    before = SurfacePoints(annulus, f.at - width - search.bin, f.at - width + search.bin);
    after = past == before ? search.tie_after : past > before;
  }
  return {after ? f.at : f.at - width,
          after ? f.at + width : f.at,
          f.points,
          f.coverage,
          OutsideRadius(f.radii, search.min_radius_points),
          1,
          f.at};
}

struct AnnulusPoint {
  double t, angle, rho;
};

// few_points: windows a pair's width and a bin long, from each annulus point on; one holding
// min_points whose coverage leaving one out is min_coverage, with fewer points inside the pipe's
// radius, holds a pair, placed by its densest bin of points as a face (PairOfFace); the windows
// with most points first, none overlapping another.
std::vector<Rim> FewPointPairs(const FaceSearch& search, std::vector<AnnulusPoint> annulus,
                               const std::vector<double>& inside,
                               const std::vector<double>& surface) {
  std::sort(annulus.begin(), annulus.end(),
            [](const AnnulusPoint& a, const AnnulusPoint& b) { return a.t < b.t; });
  std::vector<double> along;
  for (const AnnulusPoint& p : annulus)
    along.push_back(p.t);
  const double width = 2 * search.thickness, window = width + search.bin;
  std::vector<Rim> candidates;
  for (std::size_t i = 0; i < annulus.size(); ++i) {
    std::size_t e = i;
    std::vector<double> angles, radii;
    for (; e < annulus.size() && annulus[e].t <= annulus[i].t + window; ++e) {
      angles.push_back(annulus[e].angle);
      radii.push_back(annulus[e].rho);
    }
    if (angles.size() < search.min_points ||
        SurfacePoints(inside, annulus[i].t, annulus[i].t + window) >= angles.size())
      continue;
    const double coverage = CoverageLeavingOneOut(angles);
    if (coverage < search.min_coverage) continue;
    // The face: the window's densest bin of points (a stray point a pair's width off, or the
    // other face's few, would move a mean); its pair on the side PairOfFace tells.
    std::size_t best = i, best_count = 0;
    for (std::size_t k = i; k < e; ++k) {
      std::size_t n = 0;
      while (k + n < e && annulus[k + n].t <= annulus[k].t + search.bin)
        ++n;
      if (n > best_count) {
        best = k;
        best_count = n;
      }
    }
    double sum = 0;
    for (std::size_t k = best; k < best + best_count; ++k)
      sum += annulus[k].t;
    Rim pair = PairOfFace({sum / double(best_count), angles.size(), coverage, radii}, search,
                          surface, along);
    pair.points = angles.size();
    candidates.push_back(pair);
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Rim& a, const Rim& b) { return a.points > b.points; });
  std::vector<Rim> pairs;
  for (const Rim& c : candidates)
    if (std::none_of(pairs.begin(), pairs.end(),
                     [&](const Rim& p) { return c.from < p.to && p.from < c.to; }))
      pairs.push_back(c);
  std::sort(pairs.begin(), pairs.end(), [](const Rim& a, const Rim& b) { return a.from < b.from; });
  return pairs;
}

}  // namespace

std::vector<Rim> FindFlangeFaces(const FaceSearch& search, std::span<const Vec3> points) {
  const V o = E(search.origin), d = E(search.axis).normalized();
  const V u = d.unitOrthogonal(), w = d.cross(u);
  const double lo = -search.reach, hi = search.length + search.reach;
  if (search.bin <= 0 || hi <= lo || search.rim_radius <= search.pipe_radius) return {};
  const auto bins = static_cast<std::size_t>(std::ceil((hi - lo) / search.bin)) + 1;
  std::vector<FaceBin> bin(bins);
  std::vector<double> surface;  // along the axis, the points on the pipe's surface
  std::vector<double> annulus;  // along the axis, the points between the pipe and the rim
  std::vector<double> inside;   // along the axis, the points well inside the pipe's radius
  std::vector<AnnulusPoint> few;
  for (const Vec3& p : points) {
    const V r = E(p) - o;
    const double t = r.dot(d);
    if (t < lo || t > hi) continue;
    const V radial = r - t * d;
    const double rho = radial.norm();
    FaceBin& b = bin[static_cast<std::size_t>((t - lo) / search.bin)];
    if (std::abs(rho - search.pipe_radius) <= search.tolerance) {
      surface.push_back(t);
    } else if (rho < search.pipe_radius - 2 * search.tolerance) {
      ++b.inside;
      inside.push_back(t);
    } else if (rho > search.pipe_radius + search.tolerance &&
               rho <= search.rim_radius + search.tolerance) {
      b.angles.push_back(std::atan2(radial.dot(w), radial.dot(u)));
      b.radii.push_back(rho);
      b.along += t;
      annulus.push_back(t);
      few.push_back({t, b.angles.back(), rho});
    }
  }
  if (search.few_points) return FewPointPairs(search, std::move(few), inside, surface);
  // A face of a pair shows no disc inside the pipe's radius (the pipe in front hides it); one
  // whose disc is as densely seen as half its annulus is a disc across the axis — a blind
  // flange's outside face (seen head on, the rack's 150A stub at x = 28.75: 2.7 times as much
  // annulus as disc, so its raw counts passed and the flange was put one thickness past it), a
  // wall, a floor.
  const double inner = std::max(0.0, search.pipe_radius - 2 * search.tolerance),
               outer = search.rim_radius + search.tolerance,
               ring = search.pipe_radius + search.tolerance;
  const double area_ratio = (outer * outer - ring * ring) / std::max(inner * inner, 1e-12);
  auto on_face = [&](FaceBin& b) {
    return b.angles.size() >= search.min_points && b.inside < b.angles.size() &&
           double(b.inside) * area_ratio < 0.5 * double(b.angles.size()) &&
           AngularCoverage(b.angles) >= search.min_coverage;
  };
  std::vector<Face> faces;
  for (std::size_t k = 0; k < bins;) {
    if (!on_face(bin[k])) {
      ++k;
      continue;
    }
    std::size_t e = k;
    std::vector<double> angles, radii;
    double along = 0;
    for (; e < bins && on_face(bin[e]); ++e) {
      angles.insert(angles.end(), bin[e].angles.begin(), bin[e].angles.end());
      radii.insert(radii.end(), bin[e].radii.begin(), bin[e].radii.end());
      along += bin[e].along;
    }
    if (e - k <= 2)
      faces.push_back({along / angles.size(), angles.size(), AngularCoverage(angles), radii});
    k = e;
  }
  // Two faces a pair's width apart (less a bin, or more by a bin and the silhouettes' spread) are
  // one pair; a face alone is the side of the pair its station saw.
  const double width = 2 * search.thickness;
  std::vector<Rim> pairs;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const Face& f = faces[i];
    if (i + 1 < faces.size() && faces[i + 1].at - f.at >= width - search.bin &&
        faces[i + 1].at - f.at <= width + search.bin + 0.03) {
      const Face& g = faces[i + 1];
      std::vector<double> radii = f.radii;
      radii.insert(radii.end(), g.radii.begin(), g.radii.end());
      pairs.push_back({f.at, g.at, f.points + g.points, std::max(f.coverage, g.coverage),
                       OutsideRadius(std::move(radii), search.min_radius_points), 2});
      ++i;
      continue;
    }
    pairs.push_back(PairOfFace(f, search, surface, annulus));
  }
  return pairs;
}

}  // namespace asbuilt
