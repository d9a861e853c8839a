#include "tools/cli/cluster_command.hpp"

#include <cstdio>

#include "storage/shard_catalogue.hpp"
#include "tools/cli/interrupt.hpp"
#include "tools/cluster/local_launch.hpp"

namespace asbuilt::cli {

Status LaunchLocalCluster(std::uint32_t workers, Invocation& invocation) {
  ASBUILT_ASSIGN_OR_RETURN(const int code, cluster::RunLocalCluster(workers, invocation.arguments));
  if (code != 0)
    std::fprintf(stderr,
                 "asbuilt: the cluster job ended with exit code %d; what its workers committed "
                 "stays, rerun the same command to resume\n",
                 code);
  invocation.exit_code = code;
  return Status::Ok();
}

Status RunClusterCommand(const std::string& spec_text, Invocation& invocation,
                         cluster::ClusterJob job, const ClusterFinish& finish, std::FILE* closing) {
  ASBUILT_ASSIGN_OR_RETURN(const cluster::ClusterSpec spec, cluster::ParseClusterSpec(spec_text));
  if (spec.kind == cluster::ClusterSpec::Kind::kLocal)
    return LaunchLocalCluster(spec.workers, invocation);
  const cluster::MpiSession session;
  Result<cluster::ClusterJobReport> report = Status::Internal("not run");
  {
    const InterruptFlag interrupt(/*also_terminate=*/true);
    report = cluster::RunMpiJob(session, job, interrupt.flag());
  }
  if (!report.ok()) return report.status();
  if (session.rank() != 0) return Status::Ok();
  ASBUILT_RETURN_IF_ERROR(finish(report->reports));
  const std::string bands =
      report->plan.bands.empty()
          ? ""
          : " and " + std::to_string(report->plan.bands.size()) + " row band(s)";
  if (!invocation.common.quiet)
    std::fprintf(
        closing,
        "%s: %zu scan(s) in %zu store(s)%s on %d worker(s) in %.2f s; MPI moved %llu bytes in "
        "%llu progress round(s)\n",
        job.archive.c_str(), report->plan.scans(), report->plan.stores.size(), bands.c_str(),
        session.size(), report->seconds, static_cast<unsigned long long>(report->mpi_bytes),
        static_cast<unsigned long long>(report->rounds));
  return Status::Ok();
}

Result<bool> HasShards(const std::string& archive) {
  ASBUILT_ASSIGN_OR_RETURN(const auto catalogue, ReadCatalogue(archive));
  return catalogue.has_value();
}

Status RunOverShards(const cluster::ClusterJob& job, const ClusterFinish& finish) {
  ASBUILT_ASSIGN_OR_RETURN(const ShardedJobPlan plan,
                           PlanShardedJob(job.archive, job.scan, job.outputs, 1));
  std::vector<std::string> reports(plan.stores.size());
  {
    const InterruptFlag interrupt;
    ASBUILT_RETURN_IF_ERROR(
        RunWorkerStores(plan, 0, [&](TileStore& store, const JobStore& which) -> Status {
          ASBUILT_ASSIGN_OR_RETURN(reports[static_cast<std::size_t>(&which - plan.stores.data())],
                                   job.work(store, which, nullptr, interrupt.flag()));
          return Status::Ok();
        }));
  }
  return finish(reports);
}

}  // namespace asbuilt::cli
