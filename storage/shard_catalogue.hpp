// ShardCatalogue: the small file `<archive>/catalogue` that federates shard archives into one
// archive while a distributed job runs (issue 24).
//
// Owns: the catalogue's on-disk form, where shards live and how partitions are placed on them
// (AssignShards). A distributed job's workers each
// write an archive of their own (LMDB has one writer), shard k in `<archive>/shards/<k>`; the
// catalogue names how many there are and the job's partitions (a file, the shard ingesting it,
// the first scan id its scans take and how many it holds), so a rerun of the same job finds
// the same plan and resumes. The file is one blob frame (storage/blob_codec.hpp: magic, codec
// version, XXH3 of the raw bytes, Zstd) around a text body whose first line carries the
// catalogue's own version; it is replaced atomically (written aside, fsynced, renamed).
// Readers of the federated archive (engine/archive/archive_federation.hpp) and `merge`
// (engine/archive/archive_merge.hpp) build on it.
// Thread-safety: free functions; writing is the job's coordinator's, once per job.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "storage/status.hpp"

namespace asbuilt {

inline constexpr std::uint32_t kCatalogueVersion = 1;

// One partition of a distributed ingest: a source file, the shard that ingests it, the id its
// first scan takes (the id a single-process ingest of the job's files in order gives it) and
// how many scans it holds.
struct CataloguePartition {
  std::string path;  // as the job was given it
  std::uint32_t shard = 0;
  std::uint32_t first_scan_id = 0;
  std::uint32_t scans = 0;
  friend bool operator==(const CataloguePartition&, const CataloguePartition&) = default;
};

struct ShardCatalogue {
  std::uint32_t version = kCatalogueVersion;
  std::uint32_t shards = 0;  // shard k is <archive>/shards/<k>, k < shards
  std::vector<CataloguePartition> partitions;
  friend bool operator==(const ShardCatalogue&, const ShardCatalogue&) = default;
};

// The shard of each partition of `sizes` (bytes, points: any measure of work): largest first
// onto the shard with the least so far (the lowest index on ties), a pure function of the sizes,
// so every rank of a job computes the same placement.
std::vector<std::uint32_t> AssignShards(const std::vector<std::uint64_t>& sizes,
                                        std::uint32_t shards);

std::string CataloguePath(const std::string& archive);
std::string ShardDirectory(const std::string& archive, std::uint32_t shard);

// The catalogue as stored (a blob frame) and back. Decoding fails with kCorruption naming what
// is wrong (the frame's checksum, a malformed line and its number, a shard out of range) and
// with kUnsupported for a version newer than kCatalogueVersion. A path holding a line break is
// refused when encoding (kInvalidArgument).
Result<std::vector<std::uint8_t>> EncodeCatalogue(const ShardCatalogue& catalogue);
Result<ShardCatalogue> DecodeCatalogue(const std::vector<std::uint8_t>& stored,
                                       const std::string& name);

// The archive's catalogue; none when the archive has no shards. Errors name the file.
Result<std::optional<ShardCatalogue>> ReadCatalogue(const std::string& archive);
// Replaces the catalogue atomically (a crash leaves the old one or the new one).
Status WriteCatalogue(const std::string& archive, const ShardCatalogue& catalogue);
// Removes the catalogue (the archive is then its base alone); none is no error.
Status RemoveCatalogue(const std::string& archive);

}  // namespace asbuilt
