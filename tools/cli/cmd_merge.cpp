// `asbuilt merge ARCHIVE`: a distributed job's shards folded into the archive's one store.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "engine/archive/archive_merge.hpp"
#include "tools/cli/commands.hpp"

namespace asbuilt::cli {

void AddMergeCommand(CLI::App& app, Invocation& invocation) {
  auto archive = std::make_shared<std::string>();
  CLI::App* command = AddCommand(
      app, invocation, "merge",
      "Fold the shards a --cluster job wrote into the archive's one store (each shard verified "
      "first; the result is tile for tile the single-process run's), then remove them",
      [archive, &invocation]() -> Status {
        ASBUILT_ASSIGN_OR_RETURN(const MergeReport report, MergeShards(*archive));
        if (!invocation.common.quiet)
          std::printf(
              "%s: merged %u shard(s): %zu scan(s), %llu tiles, %llu meta and %llu "
              "ledger records\n",
              archive->c_str(), report.shards, report.scans.size(),
              static_cast<unsigned long long>(report.tiles),
              static_cast<unsigned long long>(report.meta_records),
              static_cast<unsigned long long>(report.ledger_records));
        return Status::Ok();
      });
  command->add_option("archive", *archive, "Archive directory")->required();
}

}  // namespace asbuilt::cli
