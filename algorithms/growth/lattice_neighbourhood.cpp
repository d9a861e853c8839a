#include "algorithms/growth/lattice_neighbourhood.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "storage/point_tile.hpp"
#include "storage/vec3.hpp"

namespace asbuilt {
namespace {

using vec3::Dot;

Vec3 ToVec(const std::array<float, 3>& n) {
  return {n[0], n[1], n[2]};
}

}  // namespace

LatticeNeighbourhood::LatticeNeighbourhood(SurfaceTiles& tiles, PointMaps& maps,
                                           const LatticeRules& rules)
    : tiles_(tiles), maps_(maps), rules_(rules) {
  const ScanInfo& scan = tiles.scan();
  spacing_ = std::max(std::abs(scan.azimuth_step), std::abs(scan.zenith_step));
  if (!(spacing_ > 0)) spacing_ = 1e-3;
}

Result<std::shared_ptr<const SurfaceTile>> LatticeNeighbourhood::Tile(std::uint32_t index) {
  ASBUILT_ASSIGN_OR_RETURN(auto tile, tiles_.Tile(index));
  if (tile) maps_.Ensure(*tile);
  return tile;
}

Status LatticeNeighbourhood::SeedPoints(std::span<const CellCoord> cells, GrowthSeed& seed) {
  const TileGrid& grid = tiles_.grid();
  const std::size_t first = seed.members.size();
  for (const CellCoord& cell : cells) {
    if (cell.column >= grid.columns() || cell.row >= grid.rows())
      return Status::InvalidArgument("seed cell outside the grid");
    const TileCoord t = grid.TileOf(cell);
    const std::uint32_t index = std::uint32_t{t.row} * grid.tile_cols() + t.col;
    ASBUILT_ASSIGN_OR_RETURN(const auto tile, Tile(index));
    if (!tile) continue;
    const std::int32_t i = tile->point_at[grid.CellIndexInTile(cell)];
    if (i < 0 || (tile->flags[i] & kFlagOutlier)) continue;
    const SurfacePoint p{index, static_cast<std::uint32_t>(i)};
    if (maps_.Label(p) != 0) continue;  // in a region, or a cell given twice
    const auto& n = tile->normals[i];
    if (n[0] == 0 && n[1] == 0 && n[2] == 0) continue;
    maps_.Label(p) = UINT32_MAX;  // taken, so a cell given twice counts once
    seed.members.push_back(p);
    seed.points.push_back(tile->positions[i]);
    seed.normals.push_back(ToVec(n));
  }
  for (std::size_t k = first; k < seed.members.size(); ++k)
    maps_.Label(seed.members[k]) = 0;
  return Status::Ok();
}

void LatticeNeighbourhood::BeginAttempt() {
  attempt_ = (next_attempt_++) & PointMaps::kAttemptMask;
  tile_.reset();
}

Status LatticeNeighbourhood::Expand(SurfacePoint p, std::vector<GrowthPoint>& out) {
  if (!tile_ || tile_->index != p.tile) {
    ASBUILT_ASSIGN_OR_RETURN(tile_, Tile(p.tile));
  }
  const SurfaceTile& tile = *tile_;
  const Vec3 pp = tile.positions[p.point];
  const double range2 = Dot(pp, pp);
  // Inside the tile (not on its border) the 8 neighbours are direct lookups.
  const std::uint32_t cell = tile.cells[p.point];
  const std::uint32_t column = cell % tile.width, row = cell / tile.width;
  const bool interior = column > 0 && row > 0 && column + 1 < tile.width && row + 1 < tile.height;
  std::shared_ptr<const SurfaceTile> other;
  for (int dr = -1; dr <= 1; ++dr)
    for (int dc = -1; dc <= 1; ++dc) {
      if (dc == 0 && dr == 0) continue;
      std::optional<SurfacePoint> q;
      if (interior) {
        const std::int32_t i = tile.point_at[(row + dr) * tile.width + (column + dc)];
        if (i < 0) continue;
        other.reset();
        q = SurfacePoint{p.tile, static_cast<std::uint32_t>(i)};
      } else {
        ASBUILT_ASSIGN_OR_RETURN(q, tiles_.LatticeNeighbour(tile, p.point, dc, dr, other));
        if (!q) continue;
        if (other && !rules_.Allows(*other)) continue;
        if (other) maps_.Ensure(*other);
      }
      const SurfaceTile& qt = other ? *other : tile;
      if (maps_.Label(*q) != 0) continue;
      std::uint32_t& stamp = maps_.Stamp(*q);
      if ((stamp & PointMaps::kAttemptMask) == attempt_) continue;
      stamp = (stamp & ~PointMaps::kAttemptMask) | attempt_;  // looked at: not again
      if (qt.flags[q->point] & kFlagOutlier) continue;
      const Vec3& qp = qt.positions[q->point];
      // The edge no longer than max_edge_factor spacings at the nearer range (squared).
      const double edge = rules_.max_edge_factor * spacing_ * (dc && dr ? 1.5 : 1.0);
      const Vec3 d{qp[0] - pp[0], qp[1] - pp[1], qp[2] - pp[2]};
      if (Dot(d, d) > edge * edge * std::min(range2, Dot(qp, qp))) continue;
      const Vec3 qn = ToVec(qt.normals[q->point]);
      if (Dot(qn, qn) < 0.5) continue;
      out.push_back({*q, qp, qn});
    }
  return Status::Ok();
}

std::vector<TileCoord> LatticeNeighbourhood::TouchedTiles() const {
  const std::uint32_t cols = tiles_.grid().tile_cols();
  std::vector<TileCoord> coords;
  for (std::uint32_t index : tiles_.TouchedTiles())
    coords.push_back(
        {static_cast<std::uint16_t>(index / cols), static_cast<std::uint16_t>(index % cols)});
  return coords;
}

Result<CellCoord> LatticeNeighbourhood::CellOf(SurfacePoint p) {
  ASBUILT_ASSIGN_OR_RETURN(const auto tile, Tile(p.tile));
  if (!tile || p.point >= tile->size())
    return Status::InvalidArgument("point " + std::to_string(p.point) + " of tile " +
                                   std::to_string(p.tile) + " is not in the scan");
  return tiles_.grid().CellAt(tile->coord, tile->cells[p.point]);
}

}  // namespace asbuilt
