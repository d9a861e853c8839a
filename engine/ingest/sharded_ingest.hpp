// Sharded ingest: the library half of `asbuilt ingest --cluster` (issue 24). An engine (MPI,
// tools/cluster/) only places partitions and collects results; what a partition is and how it
// is ingested lives here.
//
// Owns: the plan of a distributed ingest — partitions are the source files; each goes to one
// shard (largest first onto the least loaded, so every rank computes the same plan), its scans
// counted by the rank that ingests it (CountSourceScans) and numbered as a single-process
// ingest of the files in order numbers them (a running sum of the counts from the base
// archive's next scan id), the plan kept in the archive's catalogue (storage/shard_catalogue.hpp)
// so that a rerun of the same job resumes; and a shard's ingest: the ordinary Ingest into
// `<archive>/shards/<k>` with each file's first scan id given, so that every tile and scan
// record a shard holds is byte for byte the one the single-process ingest writes, and `merge`
// (engine/archive/archive_merge.hpp) only copies.
// Thread-safety: PrepareShardedIngest and WriteCatalogue once per job (its coordinator);
// IngestShard once per shard at a time (the shard's archive lock enforces it).
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "engine/ingest/ingest.hpp"
#include "storage/shard_catalogue.hpp"

namespace asbuilt {

// The scans `file` holds as ingest makes them: PTX counts its headers (reading past each scan's
// point lines without parsing them), E57 its data3D entries with points, every other format one.
// kBadInput naming the file and line for a malformed PTX header; standard input is refused.
Result<std::uint32_t> CountSourceScans(const std::string& file, std::uint64_t memory_bytes);

// The shard of each file: AssignShards (storage/shard_catalogue.hpp) of the files' sizes.

// What the coordinator finds before a job: the base archive (created when missing, with the
// options' quantum), its next scan id, and the plan of an earlier run of the same job (same
// files in the same order, same number of shards), which a rerun must follow to resume.
struct ShardedIngestStart {
  std::uint32_t first_scan_id = 0;
  std::optional<ShardCatalogue> plan;
};
// kInvalidArgument when the archive holds shards of another job (other files or another
// number of workers: `asbuilt merge` them first) or the files include standard input.
Result<ShardedIngestStart> PrepareShardedIngest(const IngestOptions& options, std::uint32_t shards);

// The plan from each file's shard and scan count.
ShardCatalogue PlanPartitions(const std::vector<std::string>& files,
                              const std::vector<std::uint32_t>& shard_of,
                              const std::vector<std::uint64_t>& scans, std::uint32_t shards,
                              std::uint32_t first_scan_id);

// Ingests the partitions of `shard` into its shard archive (`options.files` and `archive` name
// the whole job; the quantum is the base archive's). Resumes as Ingest resumes. kInternal naming
// the file when a file made other scans than counted (their ids would collide with another's).
Result<IngestReport> IngestShard(const IngestOptions& options, const ShardCatalogue& plan,
                                 std::uint32_t shard, const std::atomic<bool>* cancel);

}  // namespace asbuilt
