// `asbuilt merge ARCHIVE`: a distributed job's shards folded into the archive's one store.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "engine/archive/archive_merge.hpp"
#include "storage/archive_meta.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/overview_write.hpp"

namespace asbuilt::cli {

void AddMergeCommand(CLI::App& app, Invocation& invocation) {
  auto archive = std::make_shared<std::string>();
  CLI::App* command = AddCommand(
      app, invocation, "merge",
      "Fold the shards a --cluster job wrote into the archive's one store (each shard verified "
      "first; the result is tile for tile the single-process run's, its scans' overviews "
      "stored as ingest stores them), then remove them",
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
        // The shards' workers store their scans' overviews and the merge copies them; those
        // missing (a shard ingested with --no-overview, or by an older asbuilt) go in as a
        // single-process ingest would have put them.
        std::vector<std::uint32_t> scans;
        {
          ASBUILT_ASSIGN_OR_RETURN(auto store, OpenArchive(*archive, {.read_only = true}));
          ASBUILT_ASSIGN_OR_RETURN(const auto all, ReadScans(*store));
          for (const ScanInfo& scan : all)
            scans.push_back(scan.id);
        }
        return WriteScanOverviews(*archive, scans, {ImageKind::kReflectance},
                                  invocation.common.EffectiveThreads(),
                                  invocation.common.memory_bytes, invocation.common.quiet,
                                  /*missing_only=*/true);
      });
  command->add_option("archive", *archive, "Archive directory")->required();
}

}  // namespace asbuilt::cli
