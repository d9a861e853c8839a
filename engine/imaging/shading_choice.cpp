#include "engine/imaging/shading_choice.hpp"

#include "engine/imaging/stored_overview.hpp"

namespace asbuilt {

Result<Shading> ChooseShading(const TileStore& store, const ScanInfo& scan, ImageKind kind,
                              const std::optional<Shading>& given,
                              const std::optional<Percentiles>& percentiles, unsigned threads,
                              std::uint32_t sample_tiles) {
  if (given) return *given;
  if (!percentiles && sample_tiles == kOverviewStretchTiles) {
    ASBUILT_ASSIGN_OR_RETURN(const std::optional<Shading> stored,
                             StoredOverviewShading(store, scan, kind));
    if (stored) return *stored;
  }
  return ComputeShading(store, scan, kind, percentiles, threads, sample_tiles);
}

}  // namespace asbuilt
