// The `labels` value layer: per point the id of the detected primitive it belongs to
// (algorithms/detect.hpp), 0 for none.
//
// Owns: the layer's content (channel "primitive", uint32 × 1, in the point order of the tile's
// PointTile) and writing it once detection has finished. Detection is global (a primitive spans
// many tiles and a later seed may claim points of a tile visited earlier), so the layer cannot
// be written by the scheduler's per-tile visit; it goes through the same LayerWriter
// (engine/tiles/layer_writer.hpp) with its commit semantics — the old job record goes before the
// old tiles, this job's record (producer "detect", the detection parameters) goes in incomplete,
// each tile is committed whole, the record is marked complete last — but never resumed: an
// interrupted write leaves an incomplete record, the layer is then not to be trusted, and rerunning
// `asbuilt detect` starts it over. A reader checks LabelsLayerComplete().
// Thread-safety: one writer per archive (the caller holds the ArchiveLock); reads are pure.
#pragma once

#include <string>

#include "algorithms/detect.hpp"
#include "engine/tiles/well_known_layers.hpp"
#include "storage/layer_tile.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

inline constexpr std::string_view kLabelsLayer = layers::kLabels;
inline constexpr std::string_view kLabelsChannel = channels::kPrimitive;

// Writes `labels` (tile index → labels of its points, empty for a tile without points) as the
// layer of `scan`, unpacking one tile at a time. REQUIRES: `store` writable, no snapshot of this
// thread open, labels sized by the scan's point tiles. Errors of the store; kInvalidArgument when a
// label array does not match its point tile.
Status WriteLabelsLayer(TileStore& store, const ScanInfo& scan, const DetectLabels& labels,
                        const std::string& parameters);

// Whether `scan`'s labels layer was written to the end (its job record says complete).
Result<bool> LabelsLayerComplete(const TileStore& store, const ScanInfo& scan);

}  // namespace asbuilt
