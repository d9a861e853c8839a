#include "tests/support/sharded_archive.hpp"

#include <filesystem>

#include "storage/archive_meta.hpp"
#include "storage/blob_codec.hpp"

namespace asbuilt::testing {

Result<ShardCatalogue> IngestShardsInTurn(const IngestOptions& options, std::uint32_t shards) {
  ASBUILT_ASSIGN_OR_RETURN(const auto start, PrepareShardedIngest(options, shards));
  std::vector<std::uint64_t> sizes, counts;
  for (const std::string& file : options.files) {
    sizes.push_back(std::filesystem::file_size(file));
    ASBUILT_ASSIGN_OR_RETURN(const std::uint64_t count,
                             CountSourceScans(file, options.memory_bytes));
    counts.push_back(count);
  }
  const ShardCatalogue plan = PlanPartitions(options.files, AssignShards(sizes, shards), counts,
                                             shards, start.first_scan_id);
  ASBUILT_RETURN_IF_ERROR(WriteCatalogue(options.archive, plan));
  for (std::uint32_t k = 0; k < shards; ++k)
    ASBUILT_RETURN_IF_ERROR(IngestShard(options, plan, k, nullptr).status());
  return plan;
}

Status DamageFirstTile(const std::string& directory) {
  ASBUILT_ASSIGN_OR_RETURN(const auto store, OpenArchive(directory, {}));
  std::vector<std::uint8_t> key;
  {
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store->Snapshot());
    ASBUILT_RETURN_IF_ERROR(
        snapshot.ForEachUntil(Db::kTiles, {}, {}, [&](auto k, auto) -> Result<ReadSnapshot::Walk> {
          key.assign(k.begin(), k.end());
          return ReadSnapshot::Walk::kStop;
        }));
  }
  if (key.empty()) return Status::NotFound(directory + ": holds no tile to damage");
  WriteBatch batch;
  batch.Put(Db::kTiles, key, EncodeBlob(std::vector<std::uint8_t>(64, 7), 1));
  return store->Apply(batch).status();
}

}  // namespace asbuilt::testing
