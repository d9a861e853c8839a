// The `regions` value layer: per point of a scan the id of the segmented region (seed 001 §4.5,
// algorithms/update/discrete_contour.hpp) its mesh vertex belongs to, 0 for none.
//
// Owns: the layer's content (channel "region", uint32 × 1, in the point order of the tile's
// PointTile — the same form as detect's `labels`, so the same colouring shows it:
// `asbuilt image --kind regions`) and writing it tile by tile through the LayerWriter
// (engine/tiles/layer_writer.hpp) as the distance layer is: the job record (producer "segment",
// the segmentation's parameters) goes in first, each tile is committed whole, the record is
// marked complete last, and a rerun with the same parameters resumes after the last committed
// tile (other parameters start the layer over). It is not `labels`: that layer is detect's
// primitives, and a segmentation must not overwrite them.
// Memory: one tile's values, and the sector's vertices of the scan grouped by tile (8 bytes each).
// Thread-safety: one writer per archive (the caller holds the ArchiveLock).
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "algorithms/update/sector_mesh.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

inline constexpr std::string_view kRegionsLayer = "regions";
inline constexpr std::string_view kRegionChannel = "region";
inline constexpr std::string_view kRegionsProducer = "segment";

struct RegionLayerOptions {
  std::string parameters;  // canonical text of the segmentation: equal text, equal regions
  std::uint64_t memory_bytes = 1ull << 30;
  const std::atomic<bool>* cancel = nullptr;
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;  // after each tile
};

struct RegionLayerReport {
  std::uint64_t tiles = 0, tiles_resumed = 0;
  std::uint64_t points = 0, labelled = 0;  // labelled: points given a region (written tiles)
};

// Writes `scan`'s regions layer from `region` (per sector vertex, parallel to sector's vertices;
// only the vertices of this scan are used). REQUIRES: store writable, no snapshot of this thread
// open. kInvalidArgument when `region` does not match the sector; kCancelled when cancelled
// (committed tiles stay; a rerun resumes); errors of the store.
Result<RegionLayerReport> WriteRegionLayer(TileStore& store, const ScanInfo& scan,
                                           const SectorMesh& sector,
                                           const std::vector<std::uint32_t>& region,
                                           const RegionLayerOptions& options);

}  // namespace asbuilt
