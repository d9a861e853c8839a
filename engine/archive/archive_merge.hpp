// MergeShards: `asbuilt merge` — the shards of a distributed job folded into the archive's base,
// after which the archive is one LMDB store again and its catalogue is gone (issue 24).
//
// Owns: the fold. Each shard is verified first (engine/archive/archive_verify.hpp; a shard that
// fails is named with its first problem and nothing of it is copied), then every record of its
// `tiles`, `meta` and `ledger` databases is copied into the base unchanged, in batches of the
// base's one writer — byte for byte, so the merged archive is tile for tile the archive a
// single-process run writes (shards take their scan ids from the job's plan,
// engine/ingest/sharded_ingest.hpp). `next_scan_id` becomes the largest of all; any other
// record present in the base with other bytes is a conflict (kBadInput naming the shard and the
// key), found before anything of that shard is written. The catalogue is removed once every
// shard is in, then the shard directories. Crash-safe: until the catalogue goes, a rerun copies
// again (the same bytes); after it, the base alone is the archive.
// Thread-safety: one merge per archive, holding the archive lock of the base and of each shard
// (so no worker still writes one).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

struct MergeReport {
  std::uint32_t shards = 0;  // shards folded in
  std::uint64_t tiles = 0, meta_records = 0, ledger_records = 0;
  std::vector<std::uint32_t> scans;  // ids of the scans the shards brought
};

// kBadInput when the archive has no catalogue (nothing to merge) or a conflict; kCorruption
// naming the shard that fails verify; kInvalidArgument when a job still holds a lock.
Result<MergeReport> MergeShards(const std::string& archive);

}  // namespace asbuilt
