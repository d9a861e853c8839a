// `asbuilt verify ARCHIVE`: decode every tile, check checksums and placement; exit 3 on damage.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "engine/archive/archive_summary.hpp"
#include "engine/archive/archive_verify.hpp"
#include "tools/cli/commands.hpp"

namespace asbuilt::cli {

void AddVerifyCommand(CLI::App& app, Invocation& invocation) {
  auto archive = std::make_shared<std::string>();
  CLI::App* command = AddCommand(
      app, invocation, "verify",
      "Decode every tile and check checksums and keys (exit 3 if damaged)",
      [archive, &invocation]() -> Status {
        StoreOptions store_options;
        store_options.read_only = true;
        ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(*archive, store_options));
        std::uint64_t tiles = 0;
        if (auto summary = SummarizeArchive(*store); summary.ok())
          for (const LayerUsage& usage : summary->usage)
            tiles += usage.tiles;
        ProgressReporter progress("verify", tiles, "tiles", invocation.common.progress);
        ASBUILT_ASSIGN_OR_RETURN(VerifyReport report, VerifyArchive(*store, &progress));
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
          return Status::Corruption(*archive + ": " + std::to_string(report.tile_problems.size()) +
                                    " bad tile(s), " + std::to_string(report.meta_problems.size()) +
                                    " meta problem(s)");
        return Status::Ok();
      });
  command->add_option("archive", *archive, "Archive directory")->required();
}

}  // namespace asbuilt::cli
