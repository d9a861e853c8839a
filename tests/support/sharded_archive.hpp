// What the tests of distributed jobs share (issue 24), below the engine that places them: the
// library half of a distributed ingest run shard after shard in this process — the plan made
// from the files' sizes and scan counts as the ranks make it, the catalogue, each shard's
// ingest — and the damage the fault tests do to a store (one tile overwritten by a blob that is
// no tile, which `verify` and `merge` must find).
// Thread-safety: test helpers, the test's thread.
#pragma once

#include <cstdint>
#include <string>

#include "engine/ingest/sharded_ingest.hpp"
#include "storage/shard_catalogue.hpp"

namespace asbuilt::testing {

// `options.files` ingested into `shards` shards of `options.archive`; the plan it followed.
Result<ShardCatalogue> IngestShardsInTurn(const IngestOptions& options, std::uint32_t shards);

// The first tile (in key order) of the archive in `directory` replaced by 64 bytes of 7s in a
// valid blob frame: its checksum holds, its decode fails.
Status DamageFirstTile(const std::string& directory);

}  // namespace asbuilt::testing
