// `asbuilt verify ARCHIVE [--repair]`: decode every tile, check checksums and placement; exit 3 on
// damage; --repair recomputes bad derived tiles (algorithms/jobs/tile_repair.hpp) and checks again.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "algorithms/jobs/tile_repair.hpp"
#include "engine/archive/archive_summary.hpp"
#include "engine/archive/archive_verify.hpp"
#include "tools/cli/commands.hpp"

namespace asbuilt::cli {

namespace {

// Verifies the archive (its own read-only store, closed on return: a repair opens it to write).
Result<VerifyReport> Verify(const std::string& archive, ProgressMode mode) {
  StoreOptions store_options;
  store_options.read_only = true;
  ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(archive, store_options));
  std::uint64_t tiles = 0;
  if (auto summary = SummarizeArchive(*store); summary.ok())
    for (const LayerUsage& usage : summary->usage)
      tiles += usage.tiles;
  ProgressReporter progress("verify", tiles, "tiles", mode);
  auto report = VerifyArchive(*store, &progress);
  progress.Finish();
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
        ASBUILT_ASSIGN_OR_RETURN(VerifyReport report, Verify(*archive, invocation.common.progress));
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
          ASBUILT_ASSIGN_OR_RETURN(report, Verify(*archive, invocation.common.progress));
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
