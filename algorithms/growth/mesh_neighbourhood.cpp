#include "algorithms/growth/mesh_neighbourhood.hpp"

#include "algorithms/normals.hpp"

namespace asbuilt {

VertexHandle MeshNeighbourhood::VertexOf(SurfacePoint p) const {
  const std::uint32_t cols = view_.grid().tile_cols();
  return {{static_cast<std::uint16_t>(p.tile / cols), static_cast<std::uint16_t>(p.tile % cols)},
          p.point};
}

SurfacePoint MeshNeighbourhood::PointOf(VertexHandle v) const {
  return {std::uint32_t{v.tile.row} * view_.grid().tile_cols() + v.tile.col, v.id};
}

Status MeshNeighbourhood::Sample(VertexHandle v, GrowthPoint& sample,
                                 std::vector<VertexHandle>& ring) {
  sample.point = PointOf(v);
  ASBUILT_ASSIGN_OR_RETURN(sample.position, view_.Position(v));
  ASBUILT_RETURN_IF_ERROR(view_.Neighbours(v, ring));
  window_.clear();
  window_.push_back(sample.position);
  for (const VertexHandle& n : ring) {
    ASBUILT_ASSIGN_OR_RETURN(const Vec3 p, view_.Position(n));
    window_.push_back(p);
  }
  const NormalEstimate estimate = EstimateNormal(window_, sample.position, {0, 0, 0});
  sample.normal = estimate.estimated ? estimate.normal : Vec3{0, 0, 0};
  return Status::Ok();
}

Status MeshNeighbourhood::SeedPoints(std::span<const CellCoord> cells, GrowthSeed& seed) {
  const TileGrid& grid = view_.grid();
  std::unordered_set<std::uint64_t> seen;
  std::vector<VertexHandle> ring;
  for (const CellCoord& cell : cells) {
    if (cell.column >= grid.columns() || cell.row >= grid.rows())
      return Status::InvalidArgument("seed cell outside the grid");
    ASBUILT_ASSIGN_OR_RETURN(const auto v, view_.VertexAt(cell));
    if (!v || labels_.count(v->Key()) || !seen.insert(v->Key()).second) continue;
    GrowthPoint sample;
    ASBUILT_RETURN_IF_ERROR(Sample(*v, sample, ring));
    if (sample.normal == Vec3{0, 0, 0}) continue;
    seed.members.push_back(sample.point);
    seed.points.push_back(sample.position);
    seed.normals.push_back(sample.normal);
  }
  return Status::Ok();
}

void MeshNeighbourhood::BeginAttempt() {
  looked_at_.clear();
  rings_.clear();
  last_batch_.clear();
}

Status MeshNeighbourhood::Expand(SurfacePoint p, std::vector<GrowthPoint>& out) {
  // The last batch's vertices that did not join will not be expanded: their rings go.
  for (std::uint64_t key : last_batch_)
    if (!labels_.count(key)) rings_.erase(key);
  last_batch_.clear();
  const VertexHandle v = VertexOf(p);
  std::vector<VertexHandle> ring;
  if (auto kept = rings_.find(v.Key()); kept != rings_.end()) {
    ring = std::move(kept->second);
    rings_.erase(kept);
  } else {
    ASBUILT_RETURN_IF_ERROR(view_.Neighbours(v, ring));
  }
  for (const VertexHandle& n : ring) {
    const std::uint64_t key = n.Key();
    if (labels_.count(key) || !looked_at_.insert(key).second) continue;
    GrowthPoint sample;
    std::vector<VertexHandle> its_ring;
    ASBUILT_RETURN_IF_ERROR(Sample(n, sample, its_ring));
    if (sample.normal == Vec3{0, 0, 0}) continue;
    out.push_back(sample);
    rings_[key] = std::move(its_ring);
    last_batch_.push_back(key);
  }
  return Status::Ok();
}

std::uint32_t MeshNeighbourhood::Label(SurfacePoint p) const {
  const auto it = labels_.find(VertexOf(p).Key());
  return it == labels_.end() ? 0 : it->second;
}

void MeshNeighbourhood::SetLabel(SurfacePoint p, std::uint32_t label) {
  if (label == 0) {
    labels_.erase(VertexOf(p).Key());
  } else {
    labels_[VertexOf(p).Key()] = label;
  }
}

}  // namespace asbuilt
