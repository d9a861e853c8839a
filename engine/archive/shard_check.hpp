// DropShardFailingVerify: the fault clause of a distributed ingest (issue 24) — a shard that
// fails `verify` (a tile's checksum, a record that does not decode) is named and removed before
// the job resumes it, so the job ingests its partitions again instead of building on damage.
//
// Owns: that check and the drop. A shard's committed work otherwise stays (a rerun resumes it),
// and an unfinished ingest's tiles are not damage (archive_verify.hpp skips them), so a worker
// killed mid-job costs only its uncommitted work while a damaged shard costs its partitions.
// Thread-safety: the shard's worker alone calls it, before opening the shard to write.
#pragma once

#include <cstdint>
#include <string>

#include "storage/status.hpp"

namespace asbuilt {

// "" when shard `shard` of `archive` is absent or verifies; else it is removed and the text
// says so ("shard K (DIR) fails verify: ...; dropped, its partitions are ingested again").
// Errors when the shard cannot be read at all or cannot be removed.
Result<std::string> DropShardFailingVerify(const std::string& archive, std::uint32_t shard);

}  // namespace asbuilt
