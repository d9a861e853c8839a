#include "tools/cluster/cluster_site.hpp"

#include <cstdio>

#include "algorithms/registration/registered_pair_codec.hpp"
#include "storage/shard_catalogue.hpp"

namespace asbuilt::cluster {
namespace {

// "<pair index> <length>\n<text>" for each pair a rank registered.
std::string EncodePairs(const std::vector<std::pair<std::size_t, std::string>>& pairs) {
  std::string text;
  for (const auto& [index, pair] : pairs)
    text += std::to_string(index) + " " + std::to_string(pair.size()) + "\n" + pair;
  return text;
}

// The pairs of one rank's text into `registered` (kCorruption naming what does not decode).
Status DecodePairs(const std::string& text, const std::vector<SitePairJob>& jobs,
                   RegisteredPairs& registered) {
  for (std::size_t at = 0; at < text.size();) {
    const std::size_t line = text.find('\n', at);
    std::size_t index = 0, length = 0;
    if (line == std::string::npos ||
        std::sscanf(text.substr(at, line - at).c_str(), "%zu %zu", &index, &length) != 2 ||
        index >= jobs.size() || line + 1 + length > text.size())
      return Status::Corruption("a worker's registered pairs do not decode");
    ASBUILT_ASSIGN_OR_RETURN(RegisteredPair pair,
                             DecodeRegisteredPair(text.substr(line + 1, length)));
    registered[{jobs[index].target.id, jobs[index].source.id}] = std::move(pair);
    at = line + 1 + length;
  }
  return Status::Ok();
}

}  // namespace

Result<std::optional<ClusterSiteReport>> RunMpiSite(const MpiSession& session,
                                                    const TileStore& store,
                                                    const std::vector<ScanInfo>& scans,
                                                    SiteRegisterOptions options) {
  // The same list on every rank, and the same failure for a bad choice of scans.
  ASBUILT_ASSIGN_OR_RETURN(const std::vector<SitePairJob> jobs, SitePairJobs(scans, options));
  std::vector<std::uint64_t> sizes;
  for (const SitePairJob& job : jobs)
    sizes.push_back(job.target.stats.points + job.source.stats.points);
  const std::vector<std::uint32_t> worker_of =
      AssignShards(sizes, static_cast<std::uint32_t>(session.size()));
  ScanFeatureCache cache;
  std::vector<std::pair<std::size_t, std::string>> mine;
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    if (worker_of[k] != static_cast<std::uint32_t>(session.rank())) continue;
    auto outcome = RegisterSitePair(store, jobs[k], options, &cache);
    RegisteredPair pair{outcome.status(),
                        outcome.ok() ? std::move(outcome).value() : PairOutcome{}};
    mine.emplace_back(k, EncodeRegisteredPair(pair));
  }
  const std::vector<std::string> gathered = session.Gather(EncodePairs(mine));
  std::vector<std::uint64_t> bytes = {session.bytes_sent()};
  session.SumAll(bytes);
  if (session.rank() != 0) return std::optional<ClusterSiteReport>();
  RegisteredPairs registered;
  for (const std::string& text : gathered)
    ASBUILT_RETURN_IF_ERROR(DecodePairs(text, jobs, registered));
  options.registered = &registered;
  ClusterSiteReport report;
  ASBUILT_ASSIGN_OR_RETURN(report.result, RegisterArchiveSite(store, scans, options));
  report.pairs = registered.size();
  report.mpi_bytes = bytes[0];
  return std::optional<ClusterSiteReport>(std::move(report));
}

}  // namespace asbuilt::cluster
