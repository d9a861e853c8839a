// RepairTiles: what `asbuilt verify --repair` does with the bad tiles verify found — a derived
// tile is recomputed by the job that wrote its layer, a source tile is named with the way back.
//
// Owns: the repair policy. A bad tile of a layer a visitor wrote (normals, smoothed, mesh) is
// deleted and its visitor rerun on the scan with the parameters of the layer's job record
// (engine/tiles/layer_job_record.hpp): the record matches, so the pass resumes and computes just
// the deleted tiles (a visitor is deterministic per tile: they come back as they were written).
// A layer whose record is missing or unreadable, whose job is not a visitor (detect's labels),
// or whose parameters no longer build the same visitor is left as it is, with the command that
// rebuilds it; the points and attributes layers hold the source's data, which nothing here can
// recompute: their scan is named with its source file, to ingest again with --replace. Nothing is
// deleted that is not then recomputed.
// Thread-safety: one call per archive at a time (the visitor job takes the archive lock; the
// deletes are made under it too).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/archive/archive_verify.hpp"
#include "engine/run/progress.hpp"

namespace asbuilt {

struct TileRepairOptions {
  std::string archive;
  unsigned threads = 2;
  std::uint64_t memory_bytes = 1ull << 30;
  ProgressMode progress = ProgressMode::kAuto;
};

struct TileRepairReport {
  std::uint64_t recomputed = 0;     // bad tiles deleted and written again by their visitor
  std::uint64_t left = 0;           // bad tiles left as they are (see `advice`)
  std::vector<std::string> done;    // one line per repaired layer of a scan
  std::vector<std::string> advice;  // one line per layer that could not be repaired here
};

// Repairs what `report` (VerifyArchive of the same archive) found. Fails when the archive cannot
// be opened for writing, is locked by another job, or a visitor run fails.
Result<TileRepairReport> RepairTiles(const TileRepairOptions& options, const VerifyReport& report);

}  // namespace asbuilt
