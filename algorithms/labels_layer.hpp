// The `labels` value layer: per point the id of the detected primitive it belongs to
// (algorithms/detect.hpp), 0 for none.
//
// Owns: writing the layer through the store API the visitor scheduler uses, and reading a tile
// of it back. Detection is global (a primitive spans many tiles and a later seed may claim
// points of a tile visited earlier), so the layer cannot be written by the scheduler's per-tile
// visit; it is written once detection has finished, tile by tile, with the scheduler's
// commit semantics:
//   - the layer is entered in the catalogue (kind values, channel "primitive", uint32 × 1, in
//     the point order of the tile's PointTile);
//   - a job record (engine/visitor_ledger.hpp, visitor "detect", the detection parameters) is
//     committed with complete = false together with the deletion of the scan's old label tiles;
//   - the tiles follow through the single TileWriter, each committed whole;
//   - the record is rewritten with complete = true last.
// An interrupted write leaves a record with complete = false: the layer is then partial and is
// not to be trusted; rerunning `asbuilt detect` starts it over (detection itself is not
// resumable: it is one global pass). A reader checks LabelsLayerComplete().
// Thread-safety: one writer per archive (the caller holds the visitor lock); reads are pure.
#pragma once

#include <string>

#include "algorithms/detect.hpp"
#include "storage/layer_tile.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

inline constexpr const char* kLabelsLayer = "labels";
inline constexpr const char* kLabelsChannel = "primitive";

// Writes `labels` (tile index → labels of its points, empty for a tile without points) as the
// layer of `scan`. REQUIRES: `store` writable, no snapshot of this thread open, labels sized by
// the scan's point tiles. Errors of the store; kInvalidArgument when a label array does not
// match its point tile.
Status WriteLabelsLayer(TileStore& store, const ScanInfo& scan, const DetectLabels& labels,
                        const std::string& parameters);

// Whether `scan`'s labels layer was written to the end (its job record says complete).
Result<bool> LabelsLayerComplete(const TileStore& store, const ScanInfo& scan);

}  // namespace asbuilt
