// `asbuilt verify ARCHIVE [--repair]`: decode every tile, check checksums and placement; exit 3 on
// damage; --repair recomputes bad derived tiles (algorithms/jobs/tile_repair.hpp) and checks again.
// An unmerged --cluster job's shards are verified too, their problems named by shard.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "algorithms/jobs/tile_repair.hpp"
#include "engine/archive/archive_verify.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"

namespace asbuilt::cli {

namespace {

// Verifies one store into `report`, its problems named with `where` ("" for the archive itself).
Status VerifyStore(const TileStore& store, const std::string& where, ProgressMode mode,
                   VerifyReport& report) {
  std::uint64_t tiles = 0;
  if (auto summary = SummarizeArchive(store); summary.ok())
    for (const LayerUsage& usage : summary->usage)
      tiles += usage.tiles;
  ProgressReporter progress("verify", tiles, "tiles", mode);
  ASBUILT_ASSIGN_OR_RETURN(VerifyReport one, VerifyArchive(store, &progress));
  progress.Finish();
  report.tiles_checked += one.tiles_checked;
  report.points_checked += one.points_checked;
  for (std::string& problem : one.meta_problems)
    report.meta_problems.push_back(where + std::move(problem));
  for (TileProblem& problem : one.tile_problems) {
    problem.where = where + problem.where;
    report.tile_problems.push_back(std::move(problem));
  }
  return Status::Ok();
}

// Verifies the archive and the shards of an unmerged --cluster job (read-only stores, closed on
// return: a repair opens the archive to write); `shards` says how many there were.
Result<VerifyReport> Verify(const std::string& archive, ProgressMode mode, std::size_t& shards) {
  ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive federated, OpenFederatedReadOnly(archive));
  VerifyReport report;
  shards = federated.shards();
  for (std::size_t k = 0; k < federated.stores().size(); ++k) {
    const TileStore& store = *federated.stores()[k];
    ASBUILT_RETURN_IF_ERROR(
        VerifyStore(store, k == 0 ? "" : "shard " + store.directory() + ": ", mode, report));
  }
  return report;
}

}  // namespace

void AddVerifyCommand(CLI::App& app, Invocation& invocation) {
  auto archive = std::make_shared<std::string>();
  auto repair = std::make_shared<bool>(false);
  CLI::App* command = AddCommand(
      app, invocation, "verify",
      "Decode every tile and check checksums and keys (exit 3 if damaged); --repair recomputes "
      "bad derived tiles",
      [archive, repair, &invocation]() -> Status {
        std::size_t shards = 0;
        ASBUILT_ASSIGN_OR_RETURN(VerifyReport report,
                                 Verify(*archive, invocation.common.progress, shards));
        if (*repair && shards > 0)
          return Status::InvalidArgument(
              *archive +
              ": --repair works on a merged archive; a shard that fails verify is "
              "recomputed by removing its directory and rerunning the --cluster job");
        if (*repair && !report.tile_problems.empty()) {
          for (const TileProblem& problem : report.tile_problems)
            std::fprintf(stderr, "%s: %s: %s\n", archive->c_str(), problem.where.c_str(),
                         problem.problem.c_str());
          TileRepairOptions options;
          options.archive = *archive;
          options.threads = invocation.common.EffectiveThreads();
          options.memory_bytes = invocation.common.memory_bytes;
          options.progress = invocation.common.progress;
          ASBUILT_ASSIGN_OR_RETURN(const TileRepairReport repaired, RepairTiles(options, report));
          for (const std::string& line : repaired.done)
            std::fprintf(stderr, "%s: repaired: %s\n", archive->c_str(), line.c_str());
          for (const std::string& line : repaired.advice)
            std::fprintf(stderr, "%s: not repaired: %s\n", archive->c_str(), line.c_str());
          // What is left is checked again, and is what the exit status says.
          ASBUILT_ASSIGN_OR_RETURN(report, Verify(*archive, invocation.common.progress, shards));
        }
        for (const std::string& problem : report.meta_problems)
          std::fprintf(stderr, "%s: meta: %s\n", archive->c_str(), problem.c_str());
        for (const TileProblem& problem : report.tile_problems)
          std::fprintf(stderr, "%s: %s: %s\n", archive->c_str(), problem.where.c_str(),
                       problem.problem.c_str());
        if (!invocation.common.quiet)
          std::printf("%s: %llu tiles, %llu points checked, %zu bad tile(s)%s\n", archive->c_str(),
                      static_cast<unsigned long long>(report.tiles_checked),
                      static_cast<unsigned long long>(report.points_checked),
                      report.tile_problems.size(),
                      report.meta_problems.empty() ? "" : ", meta damaged");
        if (!report.ok())
          return Status::Corruption(
              *archive + ": " + std::to_string(report.tile_problems.size()) + " bad tile(s), " +
              std::to_string(report.meta_problems.size()) + " meta problem(s)" +
              (*repair || report.tile_problems.empty()
                   ? ""
                   : "; 'asbuilt verify --repair' recomputes bad tiles of derived layers"));
        return Status::Ok();
      });
  command->add_option("archive", *archive, "Archive directory")->required();
  command->add_flag("--repair", *repair,
                    "Recompute bad tiles of derived layers with the job that wrote them (the "
                    "points of a scan cannot be recomputed: they are named, to ingest again)");
}

}  // namespace asbuilt::cli
