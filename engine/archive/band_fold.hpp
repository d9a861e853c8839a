// FoldBands: the last step of a job over row bands (sharded_job.hpp) — each banded scan's output
// tiles and job records copied from its bands' stores into the store that holds the scan, so
// that its layers lie beside its points as after one process (readers, the federation and
// `merge` then see nothing of the bands), and the band stores removed.
//
// Owns: that copy. It runs once every band is done (each band store holds its rows' tiles and a
// complete record of the job); it writes through the LayerWriter protocol of the scan's store
// (engine/tiles/layer_writer.hpp), so an interrupted fold leaves an incomplete record there and
// the job run again resumes it, and a store already holding the job complete is left as it is.
// The tiles are the bands' bytes (a visitor is deterministic per tile), the record the one the
// whole pass writes: the scan's store ends byte for byte as one process leaves it.
// Thread-safety: one fold per archive at a time (it takes each scan store's ArchiveLock);
// REQUIRES: no other process writes the band stores meanwhile (the job's workers have ended).
#pragma once

#include <cstdint>

#include "engine/archive/sharded_job.hpp"

namespace asbuilt {

struct BandFoldReport {
  std::uint32_t scans = 0;  // banded scans folded (or found complete)
  std::uint64_t tiles = 0;  // tiles copied
};

// kNotFound naming the band when one has no complete record of a planned layer or lacks a tile
// with points of its rows (its work did not finish); kBadInput when bands of one scan recorded
// different jobs; kCorruption when a band's tile lacks one of the outputs; errors of the stores.
Result<BandFoldReport> FoldBands(const ShardedJobPlan& plan, std::uint64_t memory_bytes);

}  // namespace asbuilt
