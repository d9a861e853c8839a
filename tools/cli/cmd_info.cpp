// `asbuilt info ARCHIVE [--json]`: scans, layers and totals of an archive.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"
#include "tools/cli/summary_print.hpp"

namespace asbuilt::cli {
namespace {

struct InfoOptions {
  std::string archive;
  bool json = false;
};

}  // namespace

void AddInfoCommand(CLI::App& app, Invocation& invocation) {
  auto options = std::make_shared<InfoOptions>();
  CLI::App* command =
      AddCommand(app, invocation, "info", "Print an archive's scans, layers and totals",
                 [options]() -> Status {
                   // A --cluster job's shards, not merged yet, are part of the archive.
                   ASBUILT_ASSIGN_OR_RETURN(const FederatedArchive archive,
                                            OpenFederatedReadOnly(options->archive));
                   ASBUILT_ASSIGN_OR_RETURN(ArchiveSummary summary, SummarizeFederated(archive));
                   if (options->json)
                     std::printf("%s\n", SummaryJson(summary).dump(2).c_str());
                   else
                     PrintSummary(options->archive, summary);
                   return Status::Ok();
                 });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_flag("--json", options->json, "Print JSON instead of text");
}

}  // namespace asbuilt::cli
