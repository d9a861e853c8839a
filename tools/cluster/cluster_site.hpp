// RunMpiSite: `register --site --cluster mpi` on each rank of an MPI job (issue 24) — the pairwise
// registrations spread over the workers, the site adjusted once by rank 0.
//
// Owns: the placement of the pairs and their gathering. Every rank lists the pairs the site
// registers (SitePairJobs: the same list on each) and places them by AssignShards of the two
// scans' points; each registers its own pairs on the archive, which it opens read-only (every
// rank reads the one store; registration writes nothing until the poses), and hands rank 0 each
// outcome exactly (registered_pair_codec.hpp); rank 0 then runs the site — pose graph, loops,
// flags — from those outcomes as one process runs it from its own, so the poses it writes are the
// poses one process writes. Points never go through MPI: each rank reads the scans of its pairs.
// Thread-safety: the thread that made the session, once per process.
#pragma once

#include <optional>

#include "algorithms/registration/site_register.hpp"
#include "tools/cluster/mpi_session.hpp"

namespace asbuilt::cluster {

struct ClusterSiteReport {
  SiteRegisterResult result;
  std::size_t pairs = 0;        // registered by the workers
  std::uint64_t mpi_bytes = 0;  // payload bytes every rank handed MPI
};

// Rank 0: the site's result; the other ranks: nullopt once their pairs are in. A pair's failure
// is the pair's (reported in the site, as one process reports it); the first rank failing
// otherwise (a bad choice of scans) fails every rank with its status.
Result<std::optional<ClusterSiteReport>> RunMpiSite(const MpiSession& session,
                                                    const TileStore& store,
                                                    const std::vector<ScanInfo>& scans,
                                                    SiteRegisterOptions options);

}  // namespace asbuilt::cluster
