// Every entry of an archive's databases as bytes, for tests that prove two archives identical
// (an interrupted and resumed ingest against an uninterrupted one, any thread count or budget).
// Thread-safety: pure functions over a read-only open of the archive.
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "storage/tile_store.hpp"

namespace asbuilt::testing {

using ArchiveEntries = std::vector<std::pair<std::vector<std::uint8_t>, std::vector<std::uint8_t>>>;

// The (key, value) entries of `db` in key order; empty when the archive does not open.
ArchiveEntries DumpDatabase(const std::string& archive, Db db);
// The entries of the tiles and then the meta database.
ArchiveEntries DumpTilesAndMeta(const std::string& archive);
// "" when equal, else which entry differs first and how (instead of megabytes of bytes).
std::string FirstDifference(const ArchiveEntries& got, const ArchiveEntries& want);

}  // namespace asbuilt::testing
