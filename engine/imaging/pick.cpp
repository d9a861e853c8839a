#include "engine/imaging/pick.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

using vec3::Dot;

// Comma-separated numbers, exactly `count` of them.
Result<std::vector<double>> ParseNumbers(std::string_view text, std::size_t count,
                                         std::string_view what) {
  std::vector<double> values;
  std::size_t at = 0;
  while (at <= text.size()) {
    const std::size_t comma = std::min(text.find(',', at), text.size());
    double v = 0;
    const std::string_view part = text.substr(at, comma - at);
    const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), v);
    if (part.empty() || error != std::errc() || end != part.data() + part.size() ||
        !std::isfinite(v))
      break;
    values.push_back(v);
    at = comma + 1;
  }
  if (values.size() != count || at <= text.size())
    return Status::InvalidArgument(std::string(what) + " '" + std::string(text) + "' is not " +
                                   std::to_string(count) + " comma-separated numbers");
  return values;
}

}  // namespace

Result<BaseSurface> ParsePlane(std::string_view text) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<double> v, ParseNumbers(text, 4, "--plane"));
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(n > 0)) return Status::InvalidArgument("--plane needs a non-zero normal");
  BaseSurface surface;
  surface.type = BaseSurface::Type::kPlane;
  surface.normal = {v[0] / n, v[1] / n, v[2] / n};
  surface.d = v[3] / n;
  return surface;
}

Result<BaseSurface> ParseCylinder(std::string_view text) {
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<double> v, ParseNumbers(text, 7, "--cylinder"));
  const double n = std::sqrt(v[3] * v[3] + v[4] * v[4] + v[5] * v[5]);
  if (!(n > 0)) return Status::InvalidArgument("--cylinder needs a non-zero axis direction");
  if (!(v[6] > 0)) return Status::InvalidArgument("--cylinder needs a positive radius");
  BaseSurface surface;
  surface.type = BaseSurface::Type::kCylinder;
  surface.point = {v[0], v[1], v[2]};
  surface.axis = {v[3] / n, v[4] / n, v[5] / n};
  surface.radius = v[6];
  return surface;
}

std::optional<double> IntersectRay(const Vec3& ray, const BaseSurface& surface) {
  if (surface.type == BaseSurface::Type::kPlane) {
    // n · (t r) + d = 0.
    const double denominator = Dot(surface.normal, ray);
    if (std::abs(denominator) < 1e-12) return std::nullopt;
    const double t = -surface.d / denominator;
    if (!(t > 0)) return std::nullopt;
    return t;
  }
  // |w − (w · a) a|² = R² with w = t r − p: the part of w across the axis has length R.
  // With r⊥ = r − (r · a) a and p⊥ = p − (p · a) a: |t r⊥ − p⊥|² = R².
  const Vec3& a = surface.axis;
  const double ra = Dot(ray, a), pa = Dot(surface.point, a);
  const Vec3 r_perp{ray[0] - ra * a[0], ray[1] - ra * a[1], ray[2] - ra * a[2]};
  const Vec3 p_perp{surface.point[0] - pa * a[0], surface.point[1] - pa * a[1],
                    surface.point[2] - pa * a[2]};
  const double qa = Dot(r_perp, r_perp);
  const double qb = -2 * Dot(r_perp, p_perp);
  const double qc = Dot(p_perp, p_perp) - surface.radius * surface.radius;
  if (qa < 1e-15) return std::nullopt;  // the ray runs along the axis
  const double discriminant = qb * qb - 4 * qa * qc;
  if (discriminant < 0) return std::nullopt;
  const double root = std::sqrt(discriminant);
  // The numerically stable pair of roots.
  const double q = -0.5 * (qb + std::copysign(root, qb));
  double t0 = q / qa, t1 = q != 0 ? qc / q : t0;
  if (t0 > t1) std::swap(t0, t1);
  if (t0 > 0) return t0;
  if (t1 > 0) return t1;
  return std::nullopt;
}

Vec3 ToWorld(const ScanInfo& scan, const Vec3& p) {
  const auto& m = scan.pose;
  Vec3 w;
  for (std::size_t r = 0; r < 3; ++r)
    w[r] = m[4 * r] * p[0] + m[4 * r + 1] * p[1] + m[4 * r + 2] * p[2] + m[4 * r + 3];
  return w;
}

Result<PickResult> Pick(const TileStore& store, const ScanInfo& scan, const Vec3& ray, int window,
                        const std::optional<BaseSurface>& surface, TileCache* cells_cache) {
  const double norm = std::sqrt(Dot(ray, ray));
  if (!(norm > 0) || !std::isfinite(norm))
    return Status::InvalidArgument("a pick needs a non-zero direction");
  if (window < 0 || window > kMaxPickWindow)
    return Status::InvalidArgument("the pick window must be 0..64 cells");
  ASBUILT_ASSIGN_OR_RETURN(const ScanLattice lattice, ScanLattice::FromScan(scan));
  PickResult result;
  result.ray = {ray[0] / norm, ray[1] / norm, ray[2] / norm};
  result.angles = AnglesOf(result.ray);
  result.ray_cell = lattice.CellAt(result.angles);

  CellWindowOptions options;
  options.keep_points = true;  // the points alone: no dense channel
  options.surface_guard = false;
  options.threads = 1;
  options.shared_cache = cells_cache;
  ASBUILT_ASSIGN_OR_RETURN(auto cells, CellWindow::Open(store, scan, options));
  const auto c0 = static_cast<std::int64_t>(std::floor(result.ray_cell.column + 0.5));
  const auto r0 = static_cast<std::int64_t>(std::floor(result.ray_cell.row + 0.5));
  std::vector<CellCoord> candidates;
  std::vector<TileCoord> tiles;
  for (std::int64_t dr = -window; dr <= window; ++dr) {
    for (std::int64_t dc = -window; dc <= window; ++dc) {
      if (const auto cell = lattice.Cell(c0 + dc, r0 + dr)) {
        candidates.push_back(*cell);
        tiles.push_back(cells->grid().TileOf(*cell));
      }
    }
  }
  ASBUILT_RETURN_IF_ERROR(cells->Keep(tiles));
  double best = 0;
  for (const CellCoord& cell : candidates) {
    const auto point = cells->Point(cell);
    if (!point || !(point->range > 0)) continue;
    const double angle = AngleBetween(result.ray, point->position);
    if (!result.point || angle < best) {
      best = angle;
      result.point = point;
    }
  }
  if (result.point) result.world = ToWorld(scan, result.point->position);
  if (surface) {
    result.surface_distance = IntersectRay(result.ray, *surface);
    if (result.surface_distance) {
      const double t = *result.surface_distance;
      result.surface_scanner = {t * result.ray[0], t * result.ray[1], t * result.ray[2]};
      result.surface_world = ToWorld(scan, result.surface_scanner);
    }
  }
  return result;
}

}  // namespace asbuilt
