#include "tools/cluster/cluster_ingest.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cstdio>
#include <optional>

#include "engine/archive/shard_check.hpp"
#include "engine/ingest/sharded_ingest.hpp"
#include "storage/shard_catalogue.hpp"
#include "tools/cluster/rank_outcome.hpp"

namespace asbuilt::cluster {
namespace {

// Every rank's `local` status gathered on rank 0; whether every rank is to stop (any failed),
// and on rank 0 the first failure, named by its worker.
struct Agreement {
  bool stop = false;
  Status status;
};
Agreement Agree(const MpiSession& session, const Status& local) {
  std::vector<RankOutcome> outcomes;
  for (const std::string& text : session.Gather(EncodeOutcome(local)))
    outcomes.push_back(DecodeOutcome(text));
  Agreement agreement;
  agreement.status = FirstFailure(outcomes);
  agreement.stop = session.MaxAll(local.ok() ? 0 : 1) != 0;
  return agreement;
}

std::uint64_t SizeOf(const std::string& file) {
  struct stat st {};
  return ::stat(file.c_str(), &st) == 0 ? static_cast<std::uint64_t>(st.st_size) : 0;
}

// The counts of this rank's files at their positions, zero elsewhere.
Status CountMine(const IngestOptions& options, const std::vector<std::uint32_t>& shard_of,
                 std::uint32_t rank, std::vector<std::uint64_t>& counts) {
  counts.assign(options.files.size(), 0);
  for (std::size_t i = 0; i < options.files.size(); ++i) {
    if (shard_of[i] != rank) continue;
    ASBUILT_ASSIGN_OR_RETURN(counts[i], CountSourceScans(options.files[i], options.memory_bytes));
  }
  return Status::Ok();
}

// Rank 0: the base archive and an earlier plan, shared with every rank as {first id, found}.
Status PlanStep(const MpiSession& session, const IngestOptions& options, bool& stop) {
  const auto shards = static_cast<std::uint32_t>(session.size());
  std::vector<std::uint64_t> shared = {0, 0};
  Status local;
  if (session.rank() == 0) {
    auto start = PrepareShardedIngest(options, shards);
    local = start.status();
    if (start.ok()) shared = {start->first_scan_id, start->plan ? 1u : 0u};
  }
  Agreement agreed = Agree(session, local);
  if (agreed.stop) {
    stop = true;
    return agreed.status;
  }
  session.SumAll(shared);
  if (shared[1] != 0) return Status::Ok();  // a rerun: the catalogue holds the plan
  std::vector<std::uint64_t> sizes;
  for (const std::string& file : options.files)
    sizes.push_back(SizeOf(file));
  const std::vector<std::uint32_t> shard_of = AssignShards(sizes, shards);
  std::vector<std::uint64_t> counts;
  agreed = Agree(session,
                 CountMine(options, shard_of, static_cast<std::uint32_t>(session.rank()), counts));
  if (agreed.stop) {
    stop = true;
    return agreed.status;
  }
  session.SumAll(counts);
  if (session.rank() == 0)
    local = WriteCatalogue(options.archive, PlanPartitions(options.files, shard_of, counts, shards,
                                                           static_cast<std::uint32_t>(shared[0])));
  agreed = Agree(session, local);
  stop = agreed.stop;
  return agreed.status;
}

}  // namespace

Status RunMpiIngest(const MpiSession& session, const IngestOptions& options,
                    const std::atomic<bool>* cancel,
                    const std::function<std::string(const IngestReport&)>& describe, bool quiet,
                    const std::function<Status(const std::string& shard)>& finish_shard) {
  bool stop = false;
  const Status planned = PlanStep(session, options, stop);
  if (stop) return planned;
  Status local;
  std::string text;
  {
    auto plan = ReadCatalogue(options.archive);
    if (!plan.ok() || !*plan) {
      local = plan.ok() ? Status::Internal(options.archive + ": the catalogue vanished")
                        : plan.status();
    } else {
      const auto shard = static_cast<std::uint32_t>(session.rank());
      // A shard an earlier run left damaged is dropped first: its partitions are redone.
      auto dropped = DropShardFailingVerify(options.archive, shard);
      local = dropped.status();
      if (dropped.ok()) {
        text = *dropped;
        auto report = IngestShard(options, **plan, shard, cancel);
        local = report.status();
        // A shard given no file has no archive to finish (more workers than files).
        const bool holds =
            std::any_of((*plan)->partitions.begin(), (*plan)->partitions.end(),
                        [&](const CataloguePartition& p) { return p.shard == shard; });
        if (report.ok() && finish_shard && holds)
          local = finish_shard(ShardDirectory(options.archive, shard));
        if (report.ok()) text += describe(*report);
      }
    }
  }
  session.Barrier();  // the ranks done first sleep while the others ingest
  std::vector<RankOutcome> outcomes;
  for (const std::string& outcome : session.Gather(EncodeOutcome(local, text))) {
    outcomes.push_back(DecodeOutcome(outcome));
    std::fputs(outcomes.back().rest.c_str(), stdout);
  }
  const Status job = FirstFailure(outcomes);
  std::fflush(stdout);
  std::vector<std::uint64_t> bytes = {session.bytes_sent()};
  session.SumAll(bytes);
  if (session.rank() == 0 && job.ok() && !quiet)
    std::printf(
        "%s: %d worker(s) done; MPI moved %llu bytes; `asbuilt merge %s` folds their shards "
        "into one store\n",
        options.archive.c_str(), session.size(), static_cast<unsigned long long>(bytes[0]),
        options.archive.c_str());
  return job;
}

}  // namespace asbuilt::cluster
