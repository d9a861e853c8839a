// The job record of a derived layer: which job (a visitor, or detection), with which parameters,
// wrote a layer of a scan, and whether it finished (engine/tiles/layer_writer.hpp writes it).
//
// Owns: the record (JSON in a BlobCodec frame under "visitor/<scan id>/<layer id>" of the
// `ledger` database; the key keeps its first name, it is part of the archive format). Which tiles
// are done is not recorded here: a tile is done when its output tile exists, since each output tile
// is committed whole. The record says whether those tiles belong to this job: a rerun whose record
// matches (visitor, parameters, tile size, point count) resumes, any other starts the layer over.
// Thread-safety: value type and pure functions.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

struct LayerJobRecord {
  std::string visitor;  // the producing job: a visitor's registry name, "detect", ...
  std::string parameters, layer;
  std::uint32_t tile_size = 0;
  std::uint64_t points = 0;  // of the scan when the job started: a re-ingested scan starts over
  bool complete = false;

  // Same job: everything but `complete` agrees.
  bool SameJob(const LayerJobRecord& other) const;
};

std::string LayerJobKey(std::uint32_t scan, std::uint16_t layer);
// The prefix every job record of `scan` shares: what to delete when the scan goes.
std::string LayerJobScanPrefix(std::uint32_t scan);
std::vector<std::uint8_t> EncodeLayerJobRecord(const LayerJobRecord& record);
// kCorruption when the record does not decode.
Result<LayerJobRecord> DecodeLayerJobRecord(std::span<const std::uint8_t> blob);

}  // namespace asbuilt
