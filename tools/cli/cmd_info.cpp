// `asbuilt info ARCHIVE [--json]`: scans, layers and totals of an archive, and the band stores
// an interrupted job over row bands left (engine/archive/band_fold.hpp: their tiles are not in
// the scans' stores until the same job runs to its end).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/cli/commands.hpp"
#include "tools/cli/federated_scan.hpp"
#include "tools/cli/summary_print.hpp"

namespace asbuilt::cli {
namespace {

struct InfoOptions {
  std::string archive;
  bool json = false;
};

// The band stores under ARCHIVE/bands, by path (none once a banded job has folded them).
std::vector<std::string> PendingBandStores(const std::string& archive) {
  std::vector<std::string> stores;
  std::error_code error;
  for (const auto& entry : std::filesystem::directory_iterator(archive + "/bands", error))
    if (entry.is_directory(error)) stores.push_back(entry.path().string());
  std::sort(stores.begin(), stores.end());
  return stores;
}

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
                   const std::vector<std::string> bands = PendingBandStores(options->archive);
                   if (options->json) {
                     nlohmann::json j = SummaryJson(summary);
                     if (!bands.empty()) j["pending_band_stores"] = bands;
                     std::printf("%s\n", j.dump(2).c_str());
                     return Status::Ok();
                   }
                   PrintSummary(options->archive, summary);
                   if (!bands.empty())
                     std::printf(
                         "  %zu band store(s) of an interrupted job over row bands in "
                         "%s/bands: their tiles are not in the scans' stores yet; run "
                         "the same job again to its end to fold them\n",
                         bands.size(), options->archive.c_str());
                   return Status::Ok();
                 });
  command->add_option("archive", options->archive, "Archive directory")->required();
  command->add_flag("--json", options->json, "Print JSON instead of text");
}

}  // namespace asbuilt::cli
