#include "algorithms/lattice_growth.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "storage/point_tile.hpp"

namespace asbuilt {
namespace {

double Dot(const Vec3& a, const Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

}  // namespace

void PointMaps::Ensure(const SurfaceTile& t) {
  if (label_[t.index].size() != t.size()) {
    label_[t.index].assign(t.size(), 0);
    stamp_[t.index].assign(t.size(), 0);
  }
}

void FitSample::Add(std::uint64_t member, const Vec3& p, const Vec3& n) {
  if (member % stride) return;
  points.push_back(p);
  normals.push_back(n);
  members.push_back(member);
  if (points.size() < cap) return;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    if ((members[i] / stride) % 2 == 0) {
      points[kept] = points[i];
      normals[kept] = normals[i];
      members[kept++] = members[i];
    }
  points.resize(kept);
  normals.resize(kept);
  members.resize(kept);
  stride *= 2;
}

void FitSample::Truncate(std::uint64_t size) {
  std::size_t keep = members.size();
  while (keep > 0 && members[keep - 1] >= size)
    --keep;
  points.resize(keep);
  normals.resize(keep);
  members.resize(keep);
}

LatticeGrower::LatticeGrower(SurfaceTiles& tiles, PointMaps& maps,
                             const LatticeGrowOptions& options)
    : tiles_(tiles),
      maps_(maps),
      o_(options),
      cos_angle_(std::cos(options.angle_tolerance_degrees * std::numbers::pi / 180)) {
  const ScanInfo& scan = tiles.scan();
  spacing_ = std::max(std::abs(scan.azimuth_step), std::abs(scan.zenith_step));
  if (!(spacing_ > 0)) spacing_ = 1e-3;
}

Result<std::shared_ptr<const SurfaceTile>> LatticeGrower::Tile(std::uint32_t index) {
  ASBUILT_ASSIGN_OR_RETURN(auto tile, tiles_.Tile(index));
  if (tile) maps_.Ensure(*tile);
  return tile;
}

void LatticeGrower::Undo(GrowingRegion& r) {
  for (const SurfacePoint& m : r.members)
    if (maps_.Label(m) == r.label) maps_.Label(m) = 0;
  r.members.clear();
}

GrowingRegion LatticeGrower::Start(PrimitiveType type, std::uint32_t label,
                                   std::span<const SurfacePoint> members,
                                   std::span<const Vec3> points, std::span<const Vec3> normals,
                                   const FitResult& seed_fit) {
  GrowingRegion r;
  r.type = type;
  r.label = label;
  r.fit = seed_fit;
  r.seed_scale = seed_fit.scale;
  r.tolerance = std::max(o_.distance_tolerance, 3 * seed_fit.scale);
  r.sample.cap = o_.fit_sample;
  for (std::size_t i = 0; i < members.size(); ++i) {
    // Seed points off the seed's surface stay out (outliers inside the window).
    if (std::abs(SignedDistance(seed_fit.primitive, points[i])) > r.tolerance) continue;
    maps_.Label(members[i]) = r.label;
    r.sample.Add(r.members.size(), points[i], normals[i]);
    r.members.push_back(members[i]);
  }
  return r;
}

Result<FitResult> LatticeGrower::Refit(const GrowingRegion& r, bool final) const {
  FitOptions options;
  options.start = r.fit.primitive;
  if (final || r.sample.points.size() <= kTrackingSample) {
    options.max_iterations = final ? 100 : 30;
    return FitPrimitive(r.type, r.sample.points, r.sample.normals, options);
  }
  // Growth only tracks the surface: an even subset of the sample does (the final fit takes all).
  options.max_iterations = 30;
  const std::size_t stride = (r.sample.points.size() + kTrackingSample - 1) / kTrackingSample;
  std::vector<Vec3> points, normals;
  points.reserve(kTrackingSample);
  normals.reserve(kTrackingSample);
  for (std::size_t i = 0; i < r.sample.points.size(); i += stride) {
    points.push_back(r.sample.points[i]);
    normals.push_back(r.sample.normals[i]);
  }
  return FitPrimitive(r.type, points, normals, options);
}

Status LatticeGrower::Grow(GrowingRegion& r, std::uint64_t limit) {
  Primitive surface = r.fit.primitive;
  std::uint64_t last_fit = r.members.size();
  const std::uint32_t attempt = (next_attempt_++) & PointMaps::kAttemptMask;
  const double drift_scale = 1.5 * std::max(r.seed_scale, 0.0005);
  std::shared_ptr<const SurfaceTile> tile, other;
  for (std::size_t head = 0; head < r.members.size() && r.members.size() < limit; ++head) {
    const SurfacePoint p = r.members[head];
    if (!tile || tile->index != p.tile) {
      ASBUILT_ASSIGN_OR_RETURN(tile, Tile(p.tile));
    }
    const Vec3 pp = tile->positions[p.point];
    const double range2 = Dot(pp, pp);
    // Inside the tile (not on its border) the 8 neighbours are direct lookups.
    const std::uint32_t cell = tile->cells[p.point];
    const std::uint32_t column = cell % tile->width, row = cell / tile->width;
    const bool interior =
        column > 0 && row > 0 && column + 1 < tile->width && row + 1 < tile->height;
    for (int dr = -1; dr <= 1; ++dr)
      for (int dc = -1; dc <= 1; ++dc) {
        if (dc == 0 && dr == 0) continue;
        std::optional<SurfacePoint> q;
        if (interior) {
          const std::int32_t i = tile->point_at[(row + dr) * tile->width + (column + dc)];
          if (i < 0) continue;
          other.reset();
          q = SurfacePoint{p.tile, static_cast<std::uint32_t>(i)};
        } else {
          ASBUILT_ASSIGN_OR_RETURN(q, tiles_.LatticeNeighbour(*tile, p.point, dc, dr, other));
          if (!q) continue;
          if (other) maps_.Ensure(*other);
        }
        const SurfaceTile& qt = other ? *other : *tile;
        if (maps_.Label(*q) != 0) continue;
        std::uint32_t& stamp = maps_.Stamp(*q);
        if ((stamp & PointMaps::kAttemptMask) == attempt) continue;
        stamp = (stamp & ~PointMaps::kAttemptMask) | attempt;  // looked at: not again
        if (qt.flags[q->point] & kFlagOutlier) continue;
        const Vec3& qp = qt.positions[q->point];
        // The edge no longer than max_edge_factor spacings at the nearer range (squared).
        const double edge = o_.max_edge_factor * spacing_ * (dc && dr ? 1.5 : 1.0);
        const Vec3 d{qp[0] - pp[0], qp[1] - pp[1], qp[2] - pp[2]};
        if (Dot(d, d) > edge * edge * std::min(range2, Dot(qp, qp))) continue;
        const auto& fn = qt.normals[q->point];
        const Vec3 qn{fn[0], fn[1], fn[2]};
        if (Dot(qn, qn) < 0.5) continue;
        if (std::abs(SignedDistance(surface, qp)) > r.tolerance) continue;
        if (std::abs(Dot(qn, SurfaceNormal(surface, qp))) < cos_angle_) continue;
        maps_.Label(*q) = r.label;
        r.sample.Add(r.members.size(), qp, qn);
        r.members.push_back(*q);
      }
    if (r.members.size() >= last_fit + last_fit / 2) {
      auto fit = Refit(r, false);
      // Drift is a jump of the scale between consecutive refits; range noise (σ = a + b·r)
      // makes it rise slowly as a region reaches farther.
      if (fit.ok() && fit->scale > drift_scale && fit->scale > 1.5 * r.fit.scale) {
        // Outgrown (a tangent-continuous neighbour): back to the last good fit, and stop.
        for (std::size_t i = last_fit; i < r.members.size(); ++i)
          if (maps_.Label(r.members[i]) == r.label) maps_.Label(r.members[i]) = 0;
        r.members.resize(last_fit);
        r.sample.Truncate(last_fit);
        r.drifted = true;
        break;
      }
      if (fit.ok()) {
        surface = fit->primitive;
        r.fit = *fit;
        ++r.refits;
      }
      last_fit = r.members.size();
    }
  }
  // The final fit, on the whole sample, from the last surface.
  if (r.sample.points.size() >= 3) {
    auto fit = Refit(r, true);
    if (fit.ok()) r.fit = *fit;
  }
  return Status::Ok();
}

Result<LatticeFit> GrowSurfaceFromSeed(SurfaceTiles& tiles, std::span<const CellCoord> seed,
                                       PrimitiveType type, const LatticeGrowOptions& options,
                                       std::uint64_t max_points) {
  const TileGrid& grid = tiles.grid();
  PointMaps maps(grid.tile_count());
  LatticeGrower grower(tiles, maps, options);
  std::vector<SurfacePoint> members;
  std::vector<Vec3> points, normals;
  for (const CellCoord& cell : seed) {
    if (cell.column >= grid.columns() || cell.row >= grid.rows())
      return Status::InvalidArgument("seed cell outside the grid");
    const TileCoord t = grid.TileOf(cell);
    const std::uint32_t index = std::uint32_t{t.row} * grid.tile_cols() + t.col;
    ASBUILT_ASSIGN_OR_RETURN(const auto tile, grower.Tile(index));
    if (!tile) continue;
    const std::int32_t i = tile->point_at[grid.CellIndexInTile(cell)];
    if (i < 0 || (tile->flags[i] & kFlagOutlier)) continue;
    const SurfacePoint p{index, static_cast<std::uint32_t>(i)};
    if (maps.Label(p) != 0) continue;  // a cell given twice
    const auto& n = tile->normals[i];
    if (n[0] == 0 && n[1] == 0 && n[2] == 0) continue;
    maps.Label(p) = UINT32_MAX;  // marks it taken until Start labels it
    members.push_back(p);
    points.push_back(tile->positions[i]);
    normals.push_back({n[0], n[1], n[2]});
  }
  for (const SurfacePoint& p : members)
    maps.Label(p) = 0;
  auto seed_fit = FitPrimitive(type, points, normals);
  if (!seed_fit.ok()) return seed_fit.status().WithContext("the seed");
  GrowingRegion r = grower.Start(type, 1, members, points, normals, *seed_fit);
  ASBUILT_RETURN_IF_ERROR(grower.Grow(r, max_points));
  LatticeFit result;
  result.seed_fit = *seed_fit;
  result.fit = r.fit;
  result.points = std::move(r.members);
  result.refits = r.refits;
  result.drifted = r.drifted;
  result.distance_tolerance = r.tolerance;
  result.tiles = tiles.TouchedTiles();
  return result;
}

}  // namespace asbuilt
