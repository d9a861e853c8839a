#include "engine/ingest/sharded_ingest.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/ingest/formats/e57_reader.hpp"
#include "engine/ingest/formats/format_detect.hpp"
#include "engine/ingest/formats/ptx_format.hpp"
#include "engine/ingest/sources/text_source.hpp"
#include "storage/archive_meta.hpp"

namespace asbuilt {
namespace {

Result<std::uint32_t> CountPtxScans(const std::string& file) {
  ASBUILT_ASSIGN_OR_RETURN(TextSource source, TextSource::Open(file));
  std::string lines;
  std::uint32_t scans = 0;
  for (;;) {
    ASBUILT_ASSIGN_OR_RETURN(const bool at_end, source.AtEndIgnoringBlankLines());
    if (at_end) break;
    PtxHeader header;
    ASBUILT_RETURN_IF_ERROR(ReadPtxHeader(source, header));
    std::uint64_t left = std::uint64_t{header.columns} * header.rows;
    while (left > 0) {
      lines.clear();
      ASBUILT_ASSIGN_OR_RETURN(const std::uint64_t taken, source.TakeLines(left, 8u << 20, lines));
      if (taken == 0)
        return Status::BadInput(file + ": line " + std::to_string(source.line_number()) +
                                ": the scan of line " + std::to_string(header.line) + " ends " +
                                std::to_string(left) + " point lines early");
      left -= taken;
    }
    ++scans;
  }
  if (scans == 0) return Status::BadInput(file + ": holds no PTX scan");
  return scans;
}

Result<std::uint32_t> CountE57Scans(const std::string& file, std::uint64_t memory_bytes) {
  ASBUILT_ASSIGN_OR_RETURN(
      const auto e57,
      E57File::Open(file, file, std::max<std::uint64_t>(memory_bytes / 4, 1u << 20)));
  const auto& scans = e57->document().scans;
  const auto with_points = std::count_if(scans.begin(), scans.end(),
                                         [](const auto& scan) { return scan.record_count > 0; });
  if (with_points == 0) return Status::BadInput(file + ": holds no E57 scan with points");
  return static_cast<std::uint32_t>(with_points);
}

// The catalogue's paths and the job's files name the same partitions in the same order.
bool SameJob(const ShardCatalogue& plan, const std::vector<std::string>& files,
             std::uint32_t shards) {
  if (plan.shards != shards || plan.partitions.size() != files.size()) return false;
  for (std::size_t i = 0; i < files.size(); ++i)
    if (plan.partitions[i].path != files[i]) return false;
  return true;
}

}  // namespace

Result<std::uint32_t> CountSourceScans(const std::string& file, std::uint64_t memory_bytes) {
  if (file == "-")
    return Status::InvalidArgument("standard input cannot be ingested by a cluster: name files");
  ASBUILT_ASSIGN_OR_RETURN(const std::string head, ReadHead(file, file));
  ASBUILT_ASSIGN_OR_RETURN(const InputFormat format, DetectFormat(head, file));
  if (format == InputFormat::kPtx) return CountPtxScans(file);
  if (format == InputFormat::kE57) return CountE57Scans(file, memory_bytes);
  return 1u;
}

Result<ShardedIngestStart> PrepareShardedIngest(const IngestOptions& options,
                                                std::uint32_t shards) {
  for (const std::string& file : options.files)
    if (file == "-")
      return Status::InvalidArgument("standard input cannot be ingested by a cluster: name files");
  StoreOptions store_options;
  store_options.create = true;
  ArchiveSettings settings;
  settings.quantum = options.quantum;
  settings.created_by = "asbuilt ingest";
  ShardedIngestStart start;
  {
    ASBUILT_ASSIGN_OR_RETURN(const auto store,
                             OpenArchive(options.archive, store_options, settings));
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, store->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(const ArchiveSettings stored, ReadSettings(snapshot));
    if (options.quantum_given && std::abs(stored.quantum - options.quantum) > 1e-15)
      return Status::InvalidArgument(options.archive + ": archive quantum is " +
                                     std::to_string(stored.quantum) + " m; --quantum " +
                                     std::to_string(options.quantum) + " differs");
    ASBUILT_ASSIGN_OR_RETURN(start.first_scan_id, ReadNextScanId(snapshot));
  }
  ASBUILT_ASSIGN_OR_RETURN(start.plan, ReadCatalogue(options.archive));
  if (!start.plan) {  // shard directories a merge interrupted after its catalogue went
    std::error_code error;
    std::filesystem::remove_all(options.archive + "/shards", error);
    if (error) return Status::IoError(options.archive + "/shards: " + error.message());
  }
  if (start.plan && !SameJob(*start.plan, options.files, shards))
    return Status::InvalidArgument(
        options.archive + ": holds the shards of another job (" +
        std::to_string(start.plan->partitions.size()) + " file(s) on " +
        std::to_string(start.plan->shards) +
        " worker(s)); rerun that job to finish it, or `asbuilt merge` its shards first");
  return start;
}

ShardCatalogue PlanPartitions(const std::vector<std::string>& files,
                              const std::vector<std::uint32_t>& shard_of,
                              const std::vector<std::uint64_t>& scans, std::uint32_t shards,
                              std::uint32_t first_scan_id) {
  ShardCatalogue plan;
  plan.shards = shards;
  std::uint32_t next = first_scan_id;
  for (std::size_t i = 0; i < files.size(); ++i) {
    const auto count = static_cast<std::uint32_t>(scans[i]);
    plan.partitions.push_back({files[i], shard_of[i], next, count});
    next += count;
  }
  return plan;
}

Result<IngestReport> IngestShard(const IngestOptions& options, const ShardCatalogue& plan,
                                 std::uint32_t shard, const std::atomic<bool>* cancel) {
  IngestOptions mine = options;
  mine.archive = ShardDirectory(options.archive, shard);
  mine.files.clear();
  std::vector<const CataloguePartition*> partitions;
  for (const CataloguePartition& partition : plan.partitions) {
    if (partition.shard != shard) continue;
    partitions.push_back(&partition);
    mine.files.push_back(partition.path);
    mine.first_scan_ids.push_back(partition.first_scan_id);
  }
  {  // the shard stores coordinates in the base archive's quantum
    StoreOptions read;
    read.read_only = true;
    ASBUILT_ASSIGN_OR_RETURN(const auto base, OpenArchive(options.archive, read));
    ASBUILT_ASSIGN_OR_RETURN(const ReadSnapshot snapshot, base->Snapshot());
    ASBUILT_ASSIGN_OR_RETURN(const ArchiveSettings settings, ReadSettings(snapshot));
    mine.quantum = settings.quantum;
    mine.quantum_given = true;
  }
  if (mine.files.empty()) return IngestReport{};
  std::error_code error;
  std::filesystem::create_directories(std::filesystem::path(mine.archive).parent_path(), error);
  if (error) return Status::IoError(mine.archive + ": " + error.message());
  ASBUILT_ASSIGN_OR_RETURN(IngestReport report, Ingest(mine, cancel));
  for (std::size_t i = 0; i < report.files.size() && i < partitions.size(); ++i) {
    const CataloguePartition& partition = *partitions[i];
    for (const ScanInfo& scan : report.files[i].scans)
      if (scan.id < partition.first_scan_id || scan.id >= partition.first_scan_id + partition.scans)
        return Status::Internal(partition.path + ": was counted as " +
                                std::to_string(partition.scans) + " scan(s) from id " +
                                std::to_string(partition.first_scan_id) +
                                ", but ingest made scan " + std::to_string(scan.id));
  }
  return report;
}

}  // namespace asbuilt
