#include "algorithms/model/construct/flange_search.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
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
  double along = 0;            // sum of their positions along the axis
  std::size_t inside = 0;      // points well inside the pipe's radius
};

// Points on the pipe's own surface along the axis in (from, to).
std::size_t SurfacePoints(const std::vector<double>& surface, double from, double to) {
  return static_cast<std::size_t>(
      std::count_if(surface.begin(), surface.end(), [&](double t) { return t > from && t < to; }));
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
    } else if (rho > search.pipe_radius + search.tolerance &&
               rho <= search.rim_radius + search.tolerance) {
      b.angles.push_back(std::atan2(radial.dot(w), radial.dot(u)));
      b.along += t;
      annulus.push_back(t);
    }
  }
  auto on_face = [&](FaceBin& b) {
    return b.angles.size() >= search.min_points && b.inside < b.angles.size() &&
           AngularCoverage(b.angles) >= search.min_coverage;
  };
  struct Face {
    double at;
    std::size_t points;
    double coverage;
  };
  std::vector<Face> faces;
  for (std::size_t k = 0; k < bins;) {
    if (!on_face(bin[k])) {
      ++k;
      continue;
    }
    std::size_t e = k;
    std::vector<double> angles;
    double along = 0;
    for (; e < bins && on_face(bin[e]); ++e) {
      angles.insert(angles.end(), bin[e].angles.begin(), bin[e].angles.end());
      along += bin[e].along;
    }
    if (e - k <= 2)
      faces.push_back({along / angles.size(), angles.size(), AngularCoverage(angles)});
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
      pairs.push_back({f.at, faces[i + 1].at, f.points + faces[i + 1].points,
                       std::max(f.coverage, faces[i + 1].coverage), 0});
      ++i;
      continue;
    }
    const double margin = 0.5 * search.bin;
    std::size_t past = SurfacePoints(surface, f.at + margin, f.at + width),
                before = SurfacePoints(surface, f.at - width, f.at - margin);
    bool after = past < before;
    if (past == before) {
      // The pipe hidden (or seen) alike both sides: the pair's other face, a few points from a
      // station far along the line, tells; else the caller's side.
      past = SurfacePoints(annulus, f.at + width - search.bin, f.at + width + search.bin);
      before = SurfacePoints(annulus, f.at - width - search.bin, f.at - width + search.bin);
      after = past == before ? search.tie_after : past > before;
    }
    pairs.push_back(
        {after ? f.at : f.at - width, after ? f.at + width : f.at, f.points, f.coverage, 0});
  }
  return pairs;
}

}  // namespace asbuilt
