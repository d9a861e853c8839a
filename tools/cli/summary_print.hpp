// How `asbuilt info` and `asbuilt query ADDRESS info` print an archive's summary: the same text
// and JSON whether it was read in-process or from a server.
// Thread-safety: pure functions (printing to standard output).
#pragma once

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/archive/archive_summary.hpp"

namespace asbuilt::cli {

nlohmann::json SummaryJson(const ArchiveSummary& summary);
// The text form, headed by `archive` (the archive's path or name).
void PrintSummary(const std::string& archive, const ArchiveSummary& summary);
// "    N records read, N stored, K invalid (reasons)" (and the points an older ingest dropped), as
// `info` and `ingest` print it under a scan's line.
void PrintRecords(const ScanStats& stats, std::FILE* out = stdout);
// The scan's attributes with their types, one line (nothing when it has none).
void PrintAttributes(const std::vector<ScanAttribute>& attributes, std::FILE* out = stdout);

}  // namespace asbuilt::cli
