// The `distance` value layer: per point of a scan the distance field K (seed 001 eq 4.11) of its
// mesh vertex to a model, in the world frame (the scan's pose applied), metres, float32; NaN for a
// point that is no corner of any triangle of the scan's `mesh` layer.
//
// Owns: the layer's content (channel "distance", float32 × 1, in the point order of the tile's
// PointTile) and writing it tile by tile through the LayerWriter (engine/tiles/layer_writer.hpp)
// as the other derived layers are: the job record (producer "distance", the model's identity as
// parameters) goes in first, each tile is committed whole, the record is marked complete last,
// and a rerun with the same model resumes after the last committed tile (another model starts
// the layer over). The statistics cover every vertex of the scan: tiles done by an earlier run are
// read back into them. A tile's vertices are those its own and its 8 neighbours' mesh tiles use
// (a lattice triangle is owned by the tile of its top-left quad, an explicit one by its smallest
// corner's: engine/mesh/mesh_view.hpp).
// Memory: the model's tree, the MeshView's cache (`cache_bytes`) and one tile's points.
// Thread-safety: one writer per archive (the caller holds the ArchiveLock); distances of a tile
// are computed on the calling TBB arena.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>

#include "algorithms/update/distance_field.hpp"
#include "algorithms/update/mesh_input.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "storage/archive_meta.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// The names readers share (images read the layer too): engine/tiles/well_known_layers.hpp.
inline constexpr std::string_view kDistanceLayer = layers::kDistance;
inline constexpr std::string_view kDistanceChannel = channels::kDistance;
inline constexpr std::string_view kDistanceProducer = "distance";

struct DistanceLayerOptions {
  // Canonical text naming the model (DistanceModelIdentity): equal text, equal distances. The
  // layer's job parameters are this text and the scan's pose, so a scan moved since (asbuilt
  // pose, register) starts its layer over rather than resuming distances of the old pose.
  std::string model_parameters;
  HistogramBins bins;
  std::uint64_t cache_bytes = 256ull << 20;
  std::uint64_t memory_bytes = 1ull << 30;
  const std::atomic<bool>* cancel = nullptr;
  // After each tile: tiles done (resumed included) of tiles with points.
  std::function<void(std::uint64_t done, std::uint64_t total)> progress;
};

struct DistanceLayerReport {
  DistanceStats stats;              // over the scan's mesh vertices (missing: other points)
  std::uint64_t tiles = 0;          // tiles with points
  std::uint64_t tiles_resumed = 0;  // done by an earlier run, read back
  std::uint64_t points = 0;
  bool started_over = false;  // an earlier layer (another model) was deleted
};

// The canonical text naming a model read by ReadSolidMesh from `path`: file name, size, triangles,
// volume, and the chordal tolerance of a STEP model's tessellation.
std::string DistanceModelIdentity(const std::string& path, const SolidMesh& model, double chordal);

// Writes `scan`'s distance layer to `model` (in the world frame). REQUIRES: `store` writable, no
// snapshot of this thread open. kNotFound when the scan has no mesh layer (run asbuilt mesh);
// kCancelled when `cancel` was raised (the committed tiles stay, a rerun resumes); errors of the
// store.
Result<DistanceLayerReport> WriteDistanceLayer(TileStore& store, const ScanInfo& scan,
                                               const DistanceModel& model,
                                               const DistanceLayerOptions& options);

}  // namespace asbuilt
