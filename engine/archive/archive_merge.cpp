#include "engine/archive/archive_merge.hpp"

#include <algorithm>
#include <filesystem>
#include <memory>
#include <optional>
#include <string_view>

#include "engine/archive/archive_verify.hpp"
#include "engine/run/archive_lock.hpp"
#include "storage/archive_meta.hpp"
#include "storage/shard_catalogue.hpp"

namespace asbuilt {
namespace {

constexpr std::string_view kNextScanIdKey = "next_scan_id";
constexpr std::size_t kBatchBytes = 32u << 20;

std::string_view AsText(std::span<const std::uint8_t> bytes) {
  return {reinterpret_cast<const char*>(bytes.data()), bytes.size()};
}

// How a conflicting key is named: tile keys decoded, meta and ledger keys as text.
std::string DescribeKey(Db db, std::span<const std::uint8_t> key) {
  if (db == Db::kTiles)
    if (auto tile = DecodeTileKey(key); tile.ok()) return DescribeTileKey(*tile);
  const std::string_view text = AsText(key);
  const bool printable =
      std::all_of(text.begin(), text.end(), [](char c) { return c >= 0x20 && c < 0x7f; });
  return std::string(db == Db::kLedger ? "ledger record '" : "meta record '") +
         (printable ? std::string(text) : std::string("(binary key)")) + "'";
}

// What one shard brings: the batches of the records the base lacks.
struct ShardCopy {
  std::vector<WriteBatch> batches;
  std::uint64_t tiles = 0, meta = 0, ledger = 0;
  std::optional<std::uint32_t> next_scan_id;  // the shard's record of it, if any
  std::vector<std::uint32_t> scans;
};

// The `next_scan_id` record itself (ReadNextScanId also counts the scans, so it cannot say
// whether the record exists; the merged archive must hold it exactly when the single-process
// archive would).
Result<std::optional<std::uint32_t>> StoredNextScanId(const ReadSnapshot& snapshot) {
  ASBUILT_ASSIGN_OR_RETURN(const auto stored, snapshot.Get(Db::kMeta, kNextScanIdKey));
  if (!stored || stored->size() != 4) return std::optional<std::uint32_t>();
  std::uint32_t next = 0;
  for (const std::uint8_t byte : *stored)
    next = (next << 8) | byte;
  return std::optional<std::uint32_t>(next);
}

// The records of `shard` in `db` the base lacks, into `copy`; one the base holds with other
// bytes is a conflict.
Status Collect(const ReadSnapshot& shard, const ReadSnapshot& base, Db db, const std::string& name,
               ShardCopy& copy, std::uint64_t& copied) {
  return shard.ForEach(db, {}, [&](auto key, auto value) -> Status {
    if (db == Db::kMeta && AsText(key) == kNextScanIdKey) return Status::Ok();
    ASBUILT_ASSIGN_OR_RETURN(const auto held, base.Get(db, AsText(key)));
    if (held) {
      if (std::equal(held->begin(), held->end(), value.begin(), value.end())) return Status::Ok();
      return Status::BadInput(name + ": " + DescribeKey(db, key) +
                              " differs from the archive's; the shard belongs to another job");
    }
    if (copy.batches.empty() || copy.batches.back().bytes() > kBatchBytes)
      copy.batches.emplace_back();
    copy.batches.back().Put(db, key, std::vector<std::uint8_t>(value.begin(), value.end()));
    ++copied;
    return Status::Ok();
  });
}

// Verifies shard `name` and collects what it brings; nothing is written yet.
Result<ShardCopy> PrepareShard(const TileStore& shard, const TileStore& base,
                               const std::string& name) {
  ASBUILT_ASSIGN_OR_RETURN(const VerifyReport verified, VerifyArchive(shard));
  if (!verified.ok()) {
    const std::string first =
        !verified.meta_problems.empty()
            ? verified.meta_problems.front()
            : verified.tile_problems.front().where + ": " + verified.tile_problems.front().problem;
    return Status::Corruption(
        name + " fails verify (" + first +
        "); nothing of it was merged: remove its directory and rerun the job to "
        "ingest its partitions again");
  }
  ShardCopy copy;
  ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot from, shard.Snapshot());
  ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot into, base.Snapshot());
  ASBUILT_RETURN_IF_ERROR(Collect(from, into, Db::kTiles, name, copy, copy.tiles));
  ASBUILT_RETURN_IF_ERROR(Collect(from, into, Db::kMeta, name, copy, copy.meta));
  ASBUILT_RETURN_IF_ERROR(Collect(from, into, Db::kLedger, name, copy, copy.ledger));
  ASBUILT_ASSIGN_OR_RETURN(copy.next_scan_id, StoredNextScanId(from));
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<ScanInfo> scans, ReadScans(from));
  for (const ScanInfo& scan : scans)
    copy.scans.push_back(scan.id);
  return copy;
}

}  // namespace

Result<MergeReport> MergeShards(const std::string& archive) {
  ASBUILT_ASSIGN_OR_RETURN(const auto catalogue, ReadCatalogue(archive));
  if (!catalogue) return Status::BadInput(archive + ": has no shards to merge (no catalogue)");
  ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock lock, ArchiveLock::Acquire(archive, "merge"));
  ASBUILT_ASSIGN_OR_RETURN(auto base, OpenArchive(archive, StoreOptions{}));
  MergeReport report;
  for (std::uint32_t k = 0; k < catalogue->shards; ++k) {
    const std::string directory = ShardDirectory(archive, k);
    std::error_code error;
    if (!std::filesystem::exists(directory + "/data.mdb", error)) continue;  // it had nothing
    const std::string name = "shard " + std::to_string(k) + " (" + directory + ")";
    ASBUILT_ASSIGN_OR_RETURN(const ArchiveLock shard_lock,
                             ArchiveLock::Acquire(directory, "merge"));
    StoreOptions read;
    read.read_only = true;
    ASBUILT_ASSIGN_OR_RETURN(const auto shard, OpenArchive(directory, read));
    ASBUILT_ASSIGN_OR_RETURN(ShardCopy copy, PrepareShard(*shard, *base, name));
    for (const WriteBatch& batch : copy.batches)
      ASBUILT_RETURN_IF_ERROR(base->Apply(batch).status());
    {
      ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, base->Snapshot());
      ASBUILT_ASSIGN_OR_RETURN(const auto next, StoredNextScanId(snapshot));
      if (copy.next_scan_id && (!next || *copy.next_scan_id > *next)) {
        WriteBatch batch;
        PutNextScanId(batch, *copy.next_scan_id);
        ASBUILT_RETURN_IF_ERROR(base->Apply(batch).status());
      }
    }
    ++report.shards;
    report.tiles += copy.tiles;
    report.meta_records += copy.meta;
    report.ledger_records += copy.ledger;
    report.scans.insert(report.scans.end(), copy.scans.begin(), copy.scans.end());
  }
  // From here the base alone is the archive; the shards' directories are only disk.
  ASBUILT_RETURN_IF_ERROR(RemoveCatalogue(archive));
  std::error_code error;
  std::filesystem::remove_all(archive + "/shards", error);
  if (error) return Status::IoError(archive + "/shards: " + error.message());
  std::sort(report.scans.begin(), report.scans.end());
  return report;
}

}  // namespace asbuilt
