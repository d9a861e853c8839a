#include "algorithms/lattice_growth.hpp"

namespace asbuilt {

Result<LatticeFit> GrowSurfaceFromSeed(SurfaceTiles& tiles, std::span<const CellCoord> seed,
                                       PrimitiveType type, const LatticeGrowOptions& options,
                                       std::uint64_t max_points) {
  PointMaps maps(tiles.grid().tile_count());
  LatticeNeighbourhood lattice(tiles, maps, options);
  SeededGrowthOptions seeded;
  seeded.type = type;
  seeded.rules = options;
  seeded.max_points = max_points;
  ASBUILT_ASSIGN_OR_RETURN(SeededGrowth grown, GrowFromSeed(lattice, seed, seeded));
  return LatticeFit{std::move(grown), tiles.TouchedTiles()};
}

}  // namespace asbuilt
