// Replacing a source's scans under their ids (`ingest --replace`), crash-safe.
//
// Owns: the plan of a replace (the scans it replaces, in file order, with their names and the
// derived layers that go with them) and the two steps before the new scans are written:
//   1. BeginReplace: one transaction deletes the replaced scans' records (they vanish at once)
//      and their layer job records, and writes the source's ledger record holding the plan, not
//      yet cleared; the tiles of a half-written scan outside the plan are deleted before it;
//   2. ClearReplaced: every tile of the planned scans (points and every derived layer) deleted
//      in bounded batches; then the plan is marked cleared in memory, and the first commit of the
//      new scans stores that with their first tiles (scan_writer.hpp carries the plan along).
// An interruption before that first commit leaves the plan uncleared: the rerun deletes again
// (nothing of the new scans exists yet). After it the rerun resumes as any interrupted ingest,
// the file's k-th scan taking the k-th planned id and name (SourceIngest), so no id is lost.
// Thread-safety: one caller per archive (the ingest driver holds the archive lock); REQUIRES no
// snapshot of the calling thread open.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/ingest/pipeline/ingest_ledger.hpp"
#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// The derived layers (every layer but points and attributes) of `scan`: those with a tile or a job record, by
// name, in catalogue order.
Result<std::vector<std::string>> DerivedLayers(const ReadSnapshot& snapshot, std::uint32_t scan);

// The scans a replace of `recorded`'s source replaces: its published scans in file order (names
// from their records, layers as now), then the rest of an interrupted replace's plan.
Result<std::vector<ReplacedScan>> PlanReplace(const TileStore& store,
                                              const SourceProgress& recorded);

// Step 1 (see above) for `recorded`'s source: returns the record written, which is `identity` (the
// source's path, size and mtime as now) with the plan.
Result<SourceProgress> BeginReplace(TileStore& store, const SourceProgress& recorded,
                                    const SourceProgress& identity);

// Step 2: deletes the tiles of `progress.replacing` and sets `progress.replace_cleared`.
Status ClearReplaced(TileStore& store, SourceProgress& progress);

}  // namespace asbuilt
