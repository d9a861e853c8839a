// MeshNeighbourhood: region growing's neighbourhood over the grid mesh (seed 000 §4.2–4.3: "loads
// appropriate grids in the mesh model ... searches the adjacent vertices"), for scans that have
// no lattice with stored normals — binned clouds meshed by Delaunay (algorithms/binned_mesh.hpp)
// and archives without a `normals` layer. Where a scan has its normals, growth runs over the
// lattice instead (lattice_neighbourhood.hpp; the choice is algorithms/region_growing.hpp's).
//
// Owns: the mesh rules of adjacency and usability, and the region labels and looked-at marks of
// the points it has seen. A vertex's neighbours are those sharing a mesh triangle with it
// (MeshView::Neighbours), so depth breaks and flagged vertices are the mesh's own decision
// (algorithms/grid_mesh.hpp leaves their triangles out); a vertex is usable when the PCA of its
// one-ring (algorithms/normals.hpp EstimateNormal, facing the scanner) gives a normal.
// Why the rings are kept from a vertex's sampling to its expansion: the ring query is most of the
// cost, and every vertex that joins is first sampled as a neighbour; a ring is dropped as soon as
// its vertex is known not to have joined.
// Memory: about 100 bytes per vertex looked at (hash maps), plus a ring per vertex waiting in the
// region's queue, plus the view's cache.
// Thread-safety: one thread (with its MeshView).
#pragma once

#include <unordered_map>
#include <unordered_set>

#include "algorithms/growth/neighbourhood.hpp"
#include "engine/mesh/mesh_view.hpp"

namespace asbuilt {

class MeshNeighbourhood final : public GrowthNeighbourhood {
 public:
  // REQUIRES: `view` outlives the object.
  explicit MeshNeighbourhood(MeshView& view) : view_(view) {}

  const TileGrid& grid() const override { return view_.grid(); }
  Status SeedPoints(std::span<const CellCoord> cells, GrowthSeed& seed) override;
  void BeginAttempt() override;
  Status Expand(SurfacePoint p, std::vector<GrowthPoint>& out) override;
  std::uint32_t Label(SurfacePoint p) const override;
  void SetLabel(SurfacePoint p, std::uint32_t label) override;
  std::vector<TileCoord> TouchedTiles() const override { return view_.TouchedTiles(); }
  Result<CellCoord> CellOf(SurfacePoint p) override { return view_.CellOf(VertexOf(p)); }

  VertexHandle VertexOf(SurfacePoint p) const;
  SurfacePoint PointOf(VertexHandle v) const;

 private:
  // The position and one-ring normal of `v` (normal zero when the ring gives none); `ring`
  // receives the ring.
  Status Sample(VertexHandle v, GrowthPoint& sample, std::vector<VertexHandle>& ring);

  MeshView& view_;
  std::unordered_map<std::uint64_t, std::uint32_t> labels_;             // by VertexHandle::Key
  std::unordered_set<std::uint64_t> looked_at_;                         // in this attempt
  std::unordered_map<std::uint64_t, std::vector<VertexHandle>> rings_;  // sampled, not expanded
  std::vector<std::uint64_t> last_batch_;  // the vertices the last Expand gave out
  std::vector<Vec3> window_;
};

}  // namespace asbuilt
