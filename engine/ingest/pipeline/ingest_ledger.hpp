// The ingest ledger: per source file, what is committed, so an interrupted ingest resumes.
//
// Owns: the ledger record of one source (JSON inside a BlobCodec frame, under the key
// "source/<absolute path>" of the `ledger` database). It is written in the same transaction as
// the tiles of each finished band, so the record always describes exactly what is committed:
// the byte offset and line where reading resumes, the scan in progress with its header, next
// column, running statistics and angle estimate, and the scans already published. Also the
// store-side operations of the ledger's policy: reading a record, forgetting a source, deleting
// the tiles (and record) of a scan. A `--replace` in progress (pipeline/source_replace.hpp) keeps
// its plan in the record: the replaced scans, whose ids and names the file's scans take again in
// file order, and whether their old tiles are gone yet.
// Thread-safety: value type and pure functions; the store operations as TileStore's.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/ingest/formats/ptx_format.hpp"
#include "engine/ingest/pipeline/nominal_angles.hpp"
#include "storage/archive_meta.hpp"
#include "storage/status.hpp"
#include "storage/tile_store.hpp"

namespace asbuilt {

// A scan that a `--replace` of its source replaces: its id and name go to the source's scan of
// the same rank; `layers` are the derived layers deleted with it.
struct ReplacedScan {
  std::uint32_t id = 0;
  std::string name;
  std::vector<std::string> layers;
};

struct SourceProgress {
  std::string path;        // absolute, or "-" for standard input
  std::uint64_t size = 0;  // identity of the file the record describes
  std::int64_t mtime_ns = 0;
  bool done = false;
  std::vector<std::uint32_t> scans;    // published scan ids, in file order
  std::uint64_t offset = 0, line = 0;  // where reading resumes (a line start)
  std::uint32_t next_scan_index = 0;   // index in the file of the scan at `offset`
  bool in_scan = false;                // `offset` lies inside that scan's points
  std::uint32_t scan_id = 0;
  bool scan_has_colour = false;
  PtxHeader header;
  std::uint32_t next_column = 0;
  ScanStats stats;
  AngleEstimate angles;
  // --replace in progress (empty otherwise): the old scans in file order, and whether their
  // records, tiles and job records are deleted (then the new scans are being written).
  std::vector<ReplacedScan> replacing;
  bool replace_cleared = false;
};

std::string LedgerKey(const std::string& path);
std::vector<std::uint8_t> EncodeSourceProgress(const SourceProgress& progress);
// kCorruption naming the key when the record does not decode.
Result<SourceProgress> DecodeSourceProgress(std::span<const std::uint8_t> blob);

// The record of `path`, if the ledger has one.
Result<std::optional<SourceProgress>> ReadSourceProgress(const TileStore& store,
                                                         const std::string& path);
// Deletes the record of `path`.
Status ForgetSource(TileStore& store, const std::string& path);
// Drops the record of `path` (standard input's, which never resumes): the tiles of the scan it
// says is half written are deleted first, its published scans stay. Returns the record dropped.
Result<std::optional<SourceProgress>> DropRecord(TileStore& store, const std::string& path);
// Deletes every tile of `scan` (all layers), in batches, and with `record` its meta record first
// (so a published scan disappears at once).
Status DeleteScanData(TileStore& store, std::uint32_t scan, bool record);

}  // namespace asbuilt
