#include "algorithms/region_growing.hpp"

#include "algorithms/growth/lattice_neighbourhood.hpp"
#include "algorithms/growth/mesh_neighbourhood.hpp"
#include "algorithms/growth/seeded_growth.hpp"
#include "engine/tiles/scan_reader.hpp"
#include "engine/tiles/well_known_layers.hpp"

namespace asbuilt {
namespace {

constexpr std::string_view kGrowOverNames[] = {"auto", "lattice", "mesh"};  // GrowOver's order

SeededGrowthOptions SeededOptionsOf(const SurfaceFitOptions& o) {
  SeededGrowthOptions s;
  s.type = o.type;
  if (o.distance_tolerance) s.rules.distance_tolerance = *o.distance_tolerance;
  s.rules.angle_tolerance_degrees = o.angle_tolerance_degrees;
  s.grow = o.grow;
  s.max_points = o.max_vertices;
  s.snap = o.snap;
  s.observer = o.observer;
  return s;
}

// The growth over `neighbourhood`, reported with the region as vertices (tile, point).
Result<SurfaceFit> GrowOverNeighbourhood(GrowthNeighbourhood& neighbourhood, GrowOver over,
                                         std::span<const CellCoord> seed,
                                         const SurfaceFitOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(SeededGrowth grown,
                           GrowFromSeed(neighbourhood, seed, SeededOptionsOf(options)));
  SurfaceFit fit;
  fit.over = over;
  fit.seed_fit = grown.seed_fit;
  fit.fit = grown.fit;
  fit.snapped = std::move(grown.snapped);
  fit.refits = grown.refits;
  fit.drifted = grown.drifted;
  fit.distance_tolerance = grown.distance_tolerance;
  fit.axial_extent = grown.axial_extent;
  const std::uint32_t cols = neighbourhood.grid().tile_cols();
  fit.vertices.reserve(grown.points.size());
  for (const SurfacePoint& p : grown.points)
    fit.vertices.push_back(
        {{static_cast<std::uint16_t>(p.tile / cols), static_cast<std::uint16_t>(p.tile % cols)},
         p.point});
  fit.tiles = neighbourhood.TouchedTiles();
  return fit;
}

// Whether the scan is a lattice whose every point tile has its `normals` tile (a normals pass
// over another scan, or one interrupted, leaves it without).
Result<bool> HasLatticeNormals(const TileStore& store, const ScanInfo& scan) {
  if (!scan.structured) return false;
  ASBUILT_ASSIGN_OR_RETURN(const auto reader, ScanReader::Open(store, scan, {}));
  ASBUILT_ASSIGN_OR_RETURN(const auto layer, reader->FindLayer(layers::kNormals));
  if (!layer || layer->kind != LayerKind::kValues) return false;
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<bool> points, reader->PresentTiles(kPointsLayer));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<bool> normals, reader->PresentTiles(layer->id));
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i] && !normals[i]) return false;
  return true;
}

Result<SurfaceFit> FitOverLattice(const TileStore& store, const ScanInfo& scan,
                                  std::span<const CellCoord> seed,
                                  const SurfaceFitOptions& options) {
  ASBUILT_ASSIGN_OR_RETURN(auto tiles, SurfaceTiles::Open(store, scan, options.cache_bytes,
                                                          std::string(layers::kNormals)));
  PointMaps maps(tiles->grid().tile_count());
  LatticeNeighbourhood lattice(*tiles, maps, {});
  return GrowOverNeighbourhood(lattice, GrowOver::kLattice, seed, options);
}

}  // namespace

std::string_view GrowOverName(GrowOver over) {
  return kGrowOverNames[static_cast<int>(over)];
}

Result<GrowOver> ParseGrowOver(std::string_view name) {
  for (int i = 0; i < 3; ++i)
    if (name == kGrowOverNames[i]) return static_cast<GrowOver>(i);
  return Status::InvalidArgument("'" + std::string(name) +
                                 "' is not where a region grows (auto, lattice or mesh)");
}

Result<SurfaceFit> FitSurfaceFromSeed(const TileStore& store, const ScanInfo& scan,
                                      std::span<const CellCoord> seed,
                                      const SurfaceFitOptions& options) {
  GrowOver over = options.over;
  if (over == GrowOver::kAuto) {
    ASBUILT_ASSIGN_OR_RETURN(const bool lattice, HasLatticeNormals(store, scan));
    over = lattice ? GrowOver::kLattice : GrowOver::kMesh;
  }
  if (over == GrowOver::kLattice) return FitOverLattice(store, scan, seed, options);
  auto view = MeshView::Open(store, scan, layers::kMesh, options.cache_bytes);
  if (!view.ok() && view.status().code() == StatusCode::kNotFound &&
      options.over == GrowOver::kAuto)
    return Status::NotFound("scan " + std::to_string(scan.id) +
                            " has neither normals to grow over its lattice (run 'asbuilt "
                            "normals') nor a mesh (run 'asbuilt mesh')");
  if (!view.ok()) return view.status();
  return GrowRegion(**view, seed, options);
}

Result<SurfaceFit> GrowRegion(MeshView& view, std::span<const CellCoord> seed,
                              const SurfaceFitOptions& options) {
  MeshNeighbourhood mesh(view);
  return GrowOverNeighbourhood(mesh, GrowOver::kMesh, seed, options);
}

}  // namespace asbuilt
